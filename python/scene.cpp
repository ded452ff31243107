// volumeflies.Scene: a scene (TOML text, a dict or a scene file) with its
// volumes given in memory or as files; run() runs its scripts, render()
// draws a view, swarms maps each swarm's flies to numpy arrays, write()
// writes the [output] files exactly as `volumeflies render` does.
#include <atomic>
#include <cctype>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "compute/opencl.h"
#include "core/error.h"
#include "core/file_io.h"
#include "output/fly_frame.h"
#include "output/writer.h"
#include "scene/runner.h"
#include "scene/scene_table.h"

namespace vf::python {

namespace {

// "head.toml" or "scenes/a.TOML": one line naming a scene file, which no
// scene text can be (a TOML line is a table header or has a '=').
bool looksLikeAPath(const std::string& s) {
  if (s.size() < 6 || s.find_first_of("\n=[") != std::string::npos) return false;
  std::string ext = s.substr(s.size() - 5);
  for (char& c : ext) c = char(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".toml";
}

// What the view Python gave (None: the scene's own) drew and saw.
struct Shown {
  View view;
  ViewVisibility seen;
};

class PyScene {
 public:
  PyScene(const py::object& scene, const py::object& volumes, const py::object& seed, const py::object& maxMemory,
          const py::object& maxParticles, const py::object& threadCount, const py::object& backend,
          const py::object& device)
      : session_(limitsFrom(maxMemory, maxParticles)) {
    if (py::isinstance<py::dict>(scene)) {
      name_ = "<scene dict>";
      table_ = tomlFromPython(scene, name_);
    } else if (py::isinstance<py::str>(scene) && !looksLikeAPath(scene.cast<std::string>())) {
      name_ = "<scene text>";
      table_ = sceneTable(scene.cast<std::string>(), name_, {});
    } else if (py::isinstance<py::str>(scene) || py::hasattr(scene, "__fspath__")) {
      name_ = py::module_::import("os").attr("fspath")(scene).cast<std::string>();
      dir_ = directoryOf(name_);
      table_ = sceneTable(readFileText(name_, session_.limits()), name_, {});
    } else {
      badInput("scene: expected TOML text, a dict or a path to a scene file, not " + typeName(scene));
    }
    if (!volumes.is_none()) placeVolumes(volumes);
    const long long threads = integerArg(threadCount, "threads");
    if (threads < 0 || threads > 256) badInput("threads: must be between 0 (all cores) and 256");
    opt_.threads = int(threads);
    if (!seed.is_none()) {
      const long long s = integerArg(seed, "seed");
      if (s < 0) badInput("seed: must not be negative");
      opt_.seed = uint64_t(s);
    }
    opt_.backend = parseBackend(textArg(backend, "backend"));
    opt_.device = textArg(device, "device");
    scene_ = parsed();  // every key checked now, before any volume loads
  }

  void run(const py::object& progress) {
    checkProgress(progress);  // before runLocked, which takes any error for the run's
    Lock lock(*this);
    runLocked(progress);
  }

  py::object render(const py::object& view, const py::object& formatName, const py::object& dpi) {
    const std::string format = textArg(formatName, "format");
    if (format != "svg" && format != "pdf" && format != "png")
      badInput("format \"" + format + "\": expected \"svg\", \"pdf\" or \"png\"");
    Lock lock(*this);
    const std::optional<CameraSettings> camera = cameraOf(view);
    WriteOptions wo;
    wo.pngDpi = dpi.is_none() ? scene_.output.dpi : numberArg(dpi, "dpi");
    if (!(wo.pngDpi > 0.0 && wo.pngDpi <= 4800.0)) badInput("dpi: must be above 0 and at most 4800");
    wo.limits = session_.limits();
    runOnce();
    std::string bytes;
    RgbaImage image;
    work([&] {
      const Shown& shown = show(camera);
      const Drawing d = visualise(session_, scene_, *volumes_, shown.view, shown.seen);
      if (format == "svg") bytes = svgText(d);
      else if (format == "pdf") bytes = pdfBytes(d, "render");
      else image = rgbaImage(d, wo, "render");
    });
    if (format == "svg") return py::str(bytes);
    if (format == "pdf") return py::bytes(bytes);
    py::array_t<uint8_t> a({ssize_t(image.height), ssize_t(image.width), ssize_t(4)});
    std::copy(image.rgba.begin(), image.rgba.end(), a.mutable_data());
    return a;
  }

  std::vector<std::string> write(const py::object& outDir) {
    Lock lock(*this);
    RunOptions opt = opt_;
    if (!outDir.is_none()) opt.outDir = pathArg(outDir, "out_dir");
    if (scene_.output.files.empty())
      badInput(name_ + ": write: the scene has no [output] files (files = [\"picture.svg\", ...]); "
               "render() draws without them");
    checkOutputPaths(scene_, opt);
    runOnce();
    std::vector<std::string> written;
    work([&] {
      const Shown& shown = show(std::nullopt);
      const Drawing d = visualise(session_, scene_, *volumes_, shown.view, shown.seen);
      const ParticleSource particles{volumes_->frame(), shown.view, shown.seen};
      written = writeOutputs(session_, scene_, d, opt, &particles);
    });
    return written;
  }

  // name -> {field: array}; `visible` for the scene's own view.
  py::dict swarms() {
    Lock lock(*this);
    runOnce();
    work([&] { show(std::nullopt); });
    const FlyFrame frame(volumes_->frame(), FlyFrame::Axes::Patient);
    py::dict out;
    for (size_t i = 0; i < scene_.swarms.size(); ++i)
      out[py::str(scene_.swarms[i].style.name)] = swarmArrays(i, frame, *shown_);
    return out;
  }

  py::dict visible(const py::object& view) {
    const std::optional<CameraSettings> camera = cameraOf(view);
    Lock lock(*this);
    runOnce();
    const Shown* shown = nullptr;
    work([&] { shown = &show(camera); });
    py::dict out;
    for (size_t i = 0; i < scene_.swarms.size(); ++i) out[py::str(scene_.swarms[i].style.name)] = visibleOf(i, *shown);
    return out;
  }

  std::string repr() const {
    std::string names;
    for (const auto& s : scene_.swarms) names += (names.empty() ? "" : ", ") + s.style.name;
    return "<volumeflies.Scene " + name_ + ": " + std::to_string(scene_.swarms.size()) + " swarm(s) (" + names +
           ")" + (ran_ ? ", run" : interrupted_ ? ", run interrupted" : "") + ">";
  }

  // For a notebook: None (so the text repr shows) rather than an error
  // when there is no finished run to draw.
  py::object reprSvg() {
    {
      Lock lock(*this);
      if (!ran_ && interrupted_) return py::none();
    }
    return render(py::none(), py::str("svg"), py::none());
  }

 private:
  // Held with the GIL released, so a second Python thread waits here
  // without stopping the first one's progress callbacks. A progress
  // callback (on the scene's worker thread) that calls its own scene would
  // wait for itself: it is refused instead.
  struct Lock {
    explicit Lock(PyScene& s) : lock(s.mutex_, std::defer_lock) {
      if (s.worker_.load() == std::this_thread::get_id())
        badInput("a progress callback cannot use the scene that is running it");
      py::gil_scoped_release nogil;
      lock.lock();
    }
    std::unique_lock<std::mutex> lock;
  };

  // runReleased, noting the worker thread for Lock.
  void work(const std::function<void()>& fn, const py::object& progress = py::none()) {
    runReleased(session_, [&] {
      worker_ = std::this_thread::get_id();
      try {
        fn();
      } catch (...) {
        worker_ = std::thread::id();
        throw;
      }
      worker_ = std::thread::id();
    }, progress);
  }

  // render() draws on the default page without [output] files, which only
  // write() needs; the parser insists on them, so a scene without `files`
  // is parsed with a stand-in that is dropped again.
  Scene parsedTable(const toml::table& table) const {
    const toml::node* output = table.get("output");
    if (output && (!output->is_table() || output->as_table()->contains("files")))
      return parseSceneTable(table, name_, dir_);
    toml::table t = table;
    toml::table o = output ? *output->as_table() : toml::table{};
    o.insert_or_assign("files", toml::array{"python.svg"});
    t.insert_or_assign("output", std::move(o));
    Scene s = parseSceneTable(t, name_, dir_);
    s.output.files.clear();
    return s;
  }

  Scene parsed() const {
    Scene s = parsedTable(table_);
    for (auto& v : s.volumes) {
      auto it = provided_.find(v.name);
      if (it != provided_.end()) v.provided = it->second;
    }
    return s;
  }

  // The scene's [volume] table named `name`, made when the scene has none.
  toml::table& volumeTable(const std::string& name) {
    toml::node* node = table_.get("volume");
    if (!node) {
      table_.insert_or_assign("volume", toml::array{toml::table{{"name", name}}});
      node = table_.get("volume");
    }
    std::vector<std::string> names;
    auto nameOf = [](const toml::table& t) { return t["name"].value_or(std::string("main")); };
    if (toml::table* t = node->as_table()) {
      if (nameOf(*t) == name) return *t;
      names.push_back(nameOf(*t));
    } else if (toml::array* a = node->as_array()) {
      for (auto& e : *a)
        if (toml::table* t = e.as_table()) {
          if (nameOf(*t) == name) return *t;
          names.push_back(nameOf(*t));
        }
      if (a->is_array_of_tables() && !name.empty()) {
        a->push_back(toml::table{{"name", name}});
        return *a->back().as_table();
      }
    }
    std::string known;
    for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
    badInput(name_ + ": volumes: the scene has no volume named \"" + name + "\" (it has " + known +
             "; a lone [volume] is \"main\")");
  }

  void placeVolumes(const py::object& volumes) {
    if (!py::isinstance<py::dict>(volumes)) badInput("volumes: expected a dict of name: Volume or path");
    for (auto item : py::reinterpret_borrow<py::dict>(volumes)) {
      const std::string name = py::str(item.first).cast<std::string>();
      toml::table& t = volumeTable(name);
      if (t.contains("from"))
        badInput(name_ + ": volumes: \"" + name + "\" is derived from another volume (from = ...); give that one");
      for (const char* k : {"file", "phantom", "size"}) t.erase(k);
      if (py::isinstance<PyVolume>(item.second)) {
        provided_[name] = item.second.cast<const PyVolume&>().data;
        // Only names it in messages: the parser needs a source, the runner
        // reads the provided data first (scene/scene_volumes.cpp).
        t.insert_or_assign("file", "python:" + name);
      } else if (py::isinstance<py::str>(item.second) || py::hasattr(item.second, "__fspath__")) {
        const auto os = py::module_::import("os");
        t.insert_or_assign("file", os.attr("path").attr("abspath")(item.second).cast<std::string>());
      } else {
        badInput("volumes[\"" + name + "\"]: expected a volumeflies.Volume or a path, not " + typeName(item.second) +
                 (py::hasattr(item.second, "__array__") || py::isinstance<py::list>(item.second)
                      ? " (Volume.from_numpy makes a Volume of an array, with its spacing)"
                      : ""));
      }
    }
  }

  // [camera] with the view's keys in place of the scene's, checked by the
  // scene parser; nullopt for the scene's own view.
  std::optional<CameraSettings> cameraOf(const py::object& view) const {
    if (view.is_none()) return std::nullopt;
    if (!py::isinstance<py::dict>(view)) badInput("view: expected a dict of [camera] keys (azimuth, elevation, zoom...)");
    toml::table t = table_;
    toml::table camera;
    if (const toml::table* c = t["camera"].as_table()) camera = *c;
    for (auto&& [k, v] : tomlFromPython(view, "view")) camera.insert_or_assign(k, v);
    t.insert_or_assign("camera", std::move(camera));
    return parsedTable(t).camera;
  }

  void runLocked(const py::object& progress) {
    Scene next = parsed();
    try {
      work([&] {
        if (!volumes_) volumes_ = std::make_unique<SceneVolumes>(loadSceneVolumes(session_, next, opt_.threads));
        runScripts(session_, next, *volumes_, opt_);
      }, progress);
    } catch (const py::error_already_set&) {
      interrupted_ = true;  // Ctrl-C, or the progress callback raised
      throw;
    } catch (const Error& e) {
      interrupted_ = e.kind() == ErrorKind::Interrupted;
      throw;
    } catch (...) {
      interrupted_ = false;
      throw;
    }
    scene_ = std::move(next);
    ran_ = true;
    interrupted_ = false;
    shown_.reset();
  }

  // A scene never run runs now, and so does one whose run failed (to raise
  // its error again). One whose only run was interrupted is not run again
  // behind the caller's back: after a Ctrl-C, the next scene.swarms would
  // start the whole run over.
  void runOnce() {
    if (ran_) return;
    if (interrupted_)
      throw std::runtime_error("the scene has no finished run: its last run() was interrupted; call run() again");
    runLocked(py::none());
  }

  // The scene's own view is kept: swarms' `visible`, write and render share it.
  const Shown& show(const std::optional<CameraSettings>& camera) {
    if (!camera && shown_) return *shown_;
    View view = camera ? sceneViewFrom(scene_, *volumes_, *camera) : sceneViews(scene_, *volumes_).front();
    ViewVisibility seen = sceneVisibility(session_, scene_, *volumes_, view, opt_.threads);
    std::optional<Shown>& slot = camera ? other_ : shown_;
    slot.emplace(Shown{std::move(view), std::move(seen)});
    return *slot;
  }

  // As the PLY files have it: a filtering swarm's visibility label is 1,
  // another swarm's fly faces the eye.
  py::array_t<bool> visibleOf(size_t i, const Shown& shown) const {
    const auto& spec = scene_.swarms[i];
    const Swarm& s = spec.swarm;
    py::array_t<bool> a(ssize_t(s.size()));
    bool* out = a.mutable_data();
    for (size_t k = 0; k < s.size(); ++k) {
      if (spec.filter.enabled && i < shown.seen.labels.size()) out[k] = shown.seen.labels[i][k] == 1;
      else out[k] = Vec3d(s.normal[k]).dot(shown.view.camera.toEye(Vec3d(s.position[k]))) > 0.0;
    }
    return a;
  }

  py::dict swarmArrays(size_t i, const FlyFrame& frame, const Shown& shown) const {
    const Swarm& s = scene_.swarms[i].swarm;
    const ssize_t n = ssize_t(s.size());
    auto vectors = [&](const std::vector<Vec3f>& v, bool normal) {
      py::array_t<double> a({n, ssize_t(3)});
      double* out = a.mutable_data();
      for (size_t k = 0; k < v.size(); ++k) {
        const Vec3d p = normal ? frame.normal(v[k]) : frame.position(v[k]);
        for (int c = 0; c < 3; ++c) *out++ = p[c];
      }
      return a;
    };
    py::dict d;
    d["positions"] = vectors(s.position, false);
    d["normals"] = vectors(s.normal, true);
    py::array_t<double> random(n);
    std::copy(s.random.begin(), s.random.end(), random.mutable_data());
    d["random"] = random;
    d["visible"] = visibleOf(i, shown);
    s.forEachField([&](const char* name, const char*, const auto& f) {
      using T = typename std::decay_t<decltype(f.values)>::value_type;
      if (!f.filled()) return;
      const FieldUnit unit = fieldUnit(name);
      if constexpr (std::is_same_v<T, Vec3f>) {
        py::array_t<double> a({n, ssize_t(3)});
        double* out = a.mutable_data();
        for (size_t k = 0; k < f.values.size(); ++k) {
          const Vec3d v = frame.direction(f.values[k]);
          for (int c = 0; c < 3; ++c) *out++ = v[c];
        }
        d[name] = a;
      } else if constexpr (std::is_same_v<T, float>) {
        py::array_t<double> a(n);
        double* out = a.mutable_data();
        for (float v : f.values) *out++ = unit == FieldUnit::InverseLength ? frame.inverseLength(v) : double(v);
        d[name] = a;
      } else if constexpr (std::is_same_v<T, LinkPair>) {
        py::array_t<int32_t> a({n, ssize_t(2)});
        int32_t* out = a.mutable_data();
        for (const LinkPair& l : f.values)
          for (int c = 0; c < 2; ++c) *out++ = l[size_t(c)];
        d[name] = a;
      }
    });
    return d;
  }

  Session session_;
  std::mutex mutex_;
  std::atomic<std::thread::id> worker_{};
  toml::table table_;
  std::string name_, dir_;
  std::map<std::string, std::shared_ptr<const VoxelData>> provided_;
  RunOptions opt_;
  Scene scene_;
  std::unique_ptr<SceneVolumes> volumes_;
  bool ran_ = false;
  bool interrupted_ = false;  // the last run() stopped by Ctrl-C or its progress callback
  std::optional<Shown> shown_;
  std::optional<Shown> other_;  // the last other view asked for
};

std::string isoText(const py::object& iso) {
  if (py::isinstance<py::str>(iso)) {
    const std::string s = iso.cast<std::string>();
    for (char c : s)
      if (c == '"' || c == '\\' || static_cast<unsigned char>(c) < 0x20) badInput("iso: \"" + s + "\" is not an iso-value");
    return "\"" + s + "\"";
  }
  if (py::isinstance<py::bool_>(iso) || !py::hasattr(iso, "__float__")) badInput("iso: expected a number or a text such as \"40%\"");
  return py::repr(py::float_(iso)).cast<std::string>();
}

}  // namespace

void bindScene(py::module_& m) {
  py::class_<PyScene>(m, "Scene",
                      "A scene: TOML text, a dict of the same tables, or a path to a scene file "
                      "(docs/scene-format.md), with volumes={name: Volume or path} for its [volume] tables.")
      .def(py::init<const py::object&, const py::object&, const py::object&, const py::object&, const py::object&,
                    const py::object&, const py::object&, const py::object&>(),
           py::arg("scene"), py::arg("volumes") = py::none(), py::kw_only(), py::arg("seed") = py::none(),
           py::arg("max_memory") = py::none(), py::arg("max_particles") = py::none(), py::arg("threads") = 0,
           py::arg("backend") = "auto", py::arg("device") = "")
      .def("run", &PyScene::run, py::arg("progress") = py::none(),
           "Runs every swarm's script (again from the start when called again). progress: None or a callable "
           "(step, fraction, summary) called as the steps go, summary None until a step ends.")
      .def("render", &PyScene::render, py::arg("view") = py::none(), py::arg("format") = "svg",
           py::arg("dpi") = py::none(),
           "Draws a view (None: the scene's [camera]; a dict of [camera] keys replaces some) as SVG text, "
           "PDF bytes or a PNG's RGBA pixels (height x width x 4 uint8, at dpi, default [output] dpi). "
           "Needs no [output] table: without one, the default page. Runs the scene first when it has never "
           "run; after a first run that was interrupted, a RuntimeError until run() is called again.")
      .def("write", &PyScene::write, py::arg("out_dir") = py::none(),
           "Writes the scene's [output] files as `volumeflies render` does (into out_dir when given); "
           "returns their paths. A ValueError for a scene without [output] files.")
      .def_property_readonly("swarms", &PyScene::swarms,
                             "{swarm name: {field: numpy array}}: positions (N x 3, patient LPS mm), normals, "
                             "random, visible (the scene's view) and every field a behaviour filled (k1 k2 d1 d2 "
                             "as unit vectors, kappa1 kappa2 in 1/mm, rho, link). Runs the scene as render() "
                             "does; a RuntimeError when its only run was interrupted.")
      .def("visible", &PyScene::visible, py::arg("view") = py::none(),
           "{swarm name: bool array}: which flies the view sees.")
      .def("_repr_svg_", &PyScene::reprSvg)
      .def("__repr__", &PyScene::repr);
  m.def("iso_scene", [](const py::object& iso, const py::object& style) {
          return isoSceneText(isoText(iso), textArg(style, "style"));
        }, py::arg("iso"), py::arg("style") = "stipple",
        "TOML text of a one-swarm scene of the iso-surface `iso` (raw units, or a text such as \"40%\") of the "
        "volume \"main\", in style \"stipple\" or \"contours\": a starting point to edit.");
  m.def("demo_scene", [] { return defaultSceneText(); }, "The text of the scene `volumeflies demo` renders.");
}

}  // namespace vf::python
