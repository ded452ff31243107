#include "preview/preview.h"

#include <algorithm>
#include <chrono>
#include <cctype>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/error.h"
#include "core/file_io.h"
#include "core/session.h"
#include "output/writer.h"
#include "preview/marks_binary.h"
#include "preview/tiled_svg.h"
#include "scene/scene_table.h"

namespace vf {

namespace {

namespace fs = std::filesystem;

// Keys whose change needs only the per-view stages: the camera, the light,
// the page, the ID buffer, the annotations, and a swarm's look.
bool perViewKey(const std::string& key) {
  for (const char* top : {"camera.", "light.", "output.", "visibility.", "annotations.", "animation."})
    if (key.rfind(top, 0) == 0) return true;
  if (key.rfind("swarm.", 0) != 0) return false;
  const size_t dot = key.find('.', 6);
  if (dot == std::string::npos) return false;
  const std::string rest = key.substr(dot + 1);
  for (const char* look : {"visualiser.", "visibility.", "light."})
    if (rest.rfind(look, 0) == 0) return true;
  for (const char* look : {"colour", "depth_test", "filter", "order", "name"})
    if (rest == look) return true;
  return false;
}

// "swarm.N...." -> N-1, or -1.
int swarmOfKey(const std::string& key) {
  if (key.rfind("swarm.", 0) != 0) return -1;
  char* end = nullptr;
  const long n = std::strtol(key.c_str() + 6, &end, 10);
  return (n >= 1 && end && *end == '.') ? int(n - 1) : -1;
}

// "swarm.N.script.K...." -> K-1, or -1.
int stepOfKey(const std::string& key) {
  const int s = swarmOfKey(key);
  if (s < 0) return -1;
  const size_t at = key.find(".script.");
  if (at == std::string::npos || at != key.find('.', 6)) return -1;
  char* end = nullptr;
  const long k = std::strtol(key.c_str() + at + 8, &end, 10);
  return (k >= 1 && end && (*end == '.' || *end == 0)) ? int(k - 1) : -1;
}

// Whether swarm i's script measures lengths on the page ('step_mm' and the
// like): then a new zoom or page size moves its flies.
bool usesPageLengths(const toml::table& root, size_t i) {
  const toml::array* swarms = root["swarm"].as_array();
  if (!swarms || i >= swarms->size()) return false;
  const toml::array* script = (*swarms)[i].as_table() ? (*(*swarms)[i].as_table())["script"].as_array() : nullptr;
  if (!script) return false;
  for (const auto& step : *script)
    if (const toml::table* t = step.as_table())
      for (const auto& [k, v] : *t) {
        const std::string key(k.str());
        if (key.size() > 3 && key.compare(key.size() - 3, 3, "_mm") == 0) return true;
      }
  return false;
}

// The shortest text that reads back as the same double, always with a point
// or an exponent so TOML reads a float.
std::string shortestFloat(double d) {
  char b[40];
  for (int prec = 1; prec <= 17; ++prec) {
    std::snprintf(b, sizeof b, "%.*g", prec, d);
    if (std::strtod(b, nullptr) == d) break;
  }
  std::string t = b;
  if (t.find_first_of(".eEn") == std::string::npos) t += ".0";
  return t;
}

// toml++ writes every float with 17 digits (0.55 as 0.55000000000000004):
// rewrite each one, outside strings and comments, as its shortest exact
// text, so a tuned file reads as a person would have written it.
std::string tidyFloats(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (size_t i = 0; i < text.size();) {
    const char c = text[i];
    if (c == '#') {  // to the end of the line
      const size_t end = text.find('\n', i);
      out.append(text, i, end == std::string::npos ? std::string::npos : end - i);
      i = end == std::string::npos ? text.size() : end;
      continue;
    }
    if (c == '\'' || c == '"') {
      size_t j = i + 1;
      while (j < text.size() && text[j] != c) j += (c == '"' && text[j] == '\\') ? 2 : 1;
      out.append(text, i, std::min(j + 1, text.size()) - i);
      i = j + 1;
      continue;
    }
    const bool boundary = i == 0 || !(std::isalnum(static_cast<unsigned char>(text[i - 1])) || text[i - 1] == '_');
    if (boundary && (std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+')) {
      size_t j = i + 1;
      while (j < text.size() && (std::isdigit(static_cast<unsigned char>(text[j])) || std::strchr(".eE+-", text[j]))) ++j;
      const std::string token = text.substr(i, j - i);
      char* end = nullptr;
      const double d = std::strtod(token.c_str(), &end);
      const bool isFloat = token.find_first_of(".eE") != std::string::npos;
      out += isFloat && end && *end == 0 && std::isfinite(d) ? shortestFloat(d) : token;
      i = j;
      continue;
    }
    out += c;
    ++i;
  }
  return out;
}

}  // namespace

namespace {

std::string tomlValueText(const std::string& key, const nlohmann::json& v, int depth) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  // TOML integers are 64-bit signed; get<int64_t>() of a larger unsigned
  // one would wrap (18446744073709551615 became -1).
  if (v.is_number_unsigned() && v.get<uint64_t>() > uint64_t(std::numeric_limits<int64_t>::max()))
    badInput("'" + key + "': " + std::to_string(v.get<uint64_t>()) + " is past the largest integer a scene holds (2^63 - 1)");
  if (v.is_number_integer()) return std::to_string(v.get<int64_t>());
  if (v.is_number()) {
    const double d = v.get<double>();
    if (!std::isfinite(d)) badInput("'" + key + "': the value must be a finite number");
    return shortestFloat(d);
  }
  if (v.is_string()) {
    std::ostringstream o;
    o << toml::value<std::string>(v.get<std::string>());
    return o.str();
  }
  if (v.is_array()) {
    // No scene key nests deeper than a list of points; a 64 KB body of
    // brackets would otherwise recurse here and again in the TOML parser.
    if (depth >= 4) badInput("'" + key + "': arrays nest at most 4 deep");
    std::string t = "[";
    for (size_t i = 0; i < v.size(); ++i) {
      if (!v[i].is_number() && !v[i].is_boolean() && !v[i].is_string() && !v[i].is_array())
        badInput("'" + key + "': array entries must be numbers, booleans, strings or arrays, got " +
                 std::string(v[i].type_name()));
      t += (i ? ", " : "") + tomlValueText(key, v[i], depth + 1);
    }
    return t + "]";
  }
  badInput("'" + key + "': the value must be a number, a boolean, a string or an array, got " +
           std::string(v.type_name()));
}

}  // namespace

std::string tomlValueText(const std::string& key, const nlohmann::json& v) { return tomlValueText(key, v, 0); }

PreviewState::PreviewState(Session& session, const std::string& scenePath, const PreviewOptions& opt)
    : session_(session), path_(scenePath), dir_(directoryOf(scenePath)), opt_(opt) {
  text_ = readFileText(path_, session_.limits());
  // --seed becomes a setting like any other, so the tuned scene carries it.
  if (opt_.run.seed) {
    overrides_["seed"] = std::to_string(*opt_.run.seed);
    overrideList_ = overridesWith({});
    opt_.run.seed.reset();
  }
  Scene first = parseSceneTable(sceneTable(text_, path_, overrideList_), path_, dir_);
  volumes_ = std::make_unique<SceneVolumes>(loadSceneVolumes(session_, first, opt_.run.threads));
  volumesJson_ = volumesState(first, *volumes_);
  run(std::move(first), {});
}

PreviewState::~PreviewState() = default;

std::vector<std::string> PreviewState::overridesWith(const std::map<std::string, std::string>& changes) const {
  std::map<std::string, std::string> all = overrides_;
  for (const auto& [k, v] : changes) all[k] = v;
  std::vector<std::string> out;
  for (const auto& [k, v] : all) out.push_back(k + "=" + v);
  return out;
}

void PreviewState::set(const nlohmann::json& changes) {
  if (!changes.is_object() || changes.empty())
    badInput("request: 'set' must be an object of KEY.PATH: value pairs, e.g. {\"camera.azimuth\": 30}");
  std::map<std::string, std::string> next;
  for (const auto& [key, value] : changes.items()) {
    if (key.empty() || key.size() > 200 || key.find_first_not_of("abcdefghijklmnopqrstuvwxyz0123456789_.") != std::string::npos)
      badInput("request: '" + (key.size() > 60 ? key.substr(0, 60) + "..." : key) +
               "' is not a scene key (KEY.PATH of lower-case names and 1-based indices)");
    next[key] = tomlValueText(key, value);
  }
  const std::vector<std::string> list = overridesWith(next);
  Scene scene = parseSceneTable(sceneTable(text_, path_, list), path_, dir_);
  // Only what differs from the current overrides counts as changed.
  std::map<std::string, std::string> changed;
  for (const auto& [k, v] : next) {
    auto it = overrides_.find(k);
    if (it == overrides_.end() || it->second != v) changed[k] = v;
  }
  const auto savedOverrides = overrides_;
  const auto savedList = overrideList_;
  for (const auto& [k, v] : next) overrides_[k] = v;
  overrideList_ = list;
  // Turning the camera moves no fly and no length measured on the page (the
  // framing radius is the data's bounding sphere whatever the angles), so a
  // drag redraws the flies as they are, without the scripts' resume, which
  // copies every fly (14 MB and a fifth of a turn's time on the demo).
  const bool turnOnly = !changed.empty() && std::all_of(changed.begin(), changed.end(), [](const auto& kv) {
    return kv.first == "camera.azimuth" || kv.first == "camera.elevation" || kv.first == "camera.roll";
  });
  if (turnOnly && !scene_.swarms.empty()) {
    const auto start = std::chrono::steady_clock::now();
    const CameraSettings shown = scene_.camera;
    scene_.camera = scene.camera;
    try {
      draw();
    } catch (...) {
      scene_.camera = shown;
      overrides_ = savedOverrides;
      overrideList_ = savedList;
      throw;
    }
    rerun_.clear();
    seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return;
  }
  try {
    run(std::move(scene), changed);
  } catch (...) {
    // A refusal after parsing (an iso-value no surface crosses, a memory
    // limit): keep what was shown, as if the request never came.
    overrides_ = savedOverrides;
    overrideList_ = savedList;
    throw;
  }
}

void PreviewState::run(Scene next, const std::map<std::string, std::string>& changed) {
  const auto start = std::chrono::steady_clock::now();
  const toml::table table = sceneTable(text_, path_, overrideList_);
  bool volumesChanged = !volumes_;
  bool allChanged = snapshots_.swarms() != next.swarms.size();
  std::vector<int> from(next.swarms.size(), std::numeric_limits<int>::max());  // first step to re-run
  for (const auto& [key, value] : changed) {
    if (key.rfind("volume", 0) == 0) volumesChanged = true;
    if (perViewKey(key)) continue;
    const int s = swarmOfKey(key), k = stepOfKey(key);
    if (s < 0 || size_t(s) >= from.size()) {
      allChanged = true;
    } else {
      from[size_t(s)] = std::min(from[size_t(s)], k >= 0 ? k : 0);
    }
  }
  // Everything new is made beside the old and swapped in only once the
  // scripts succeeded, so a refused change leaves the preview as it was.
  std::unique_ptr<SceneVolumes> reloaded;
  if (volumesChanged && !scene_.swarms.empty())
    reloaded = std::make_unique<SceneVolumes>(loadSceneVolumes(session_, next, opt_.run.threads));
  const SceneVolumes& volumes = reloaded ? *reloaded : *volumes_;
  if (volumesChanged || (!scene_.swarms.empty() &&
                         pageMmPerUnit(next, volumes) != pageMmPerUnit(scene_, volumes))) {
    for (size_t i = 0; i < from.size(); ++i)
      if (volumesChanged || usesPageLengths(table, i)) from[i] = 0;
  }
  if (allChanged || scene_.swarms.empty())
    for (auto& f : from) f = 0;
  // A copy starts from its source's flies: it follows its source.
  for (size_t i = 0; i < next.swarms.size(); ++i)
    if (next.swarms[i].copyOf >= 0 && from[size_t(next.swarms[i].copyOf)] != std::numeric_limits<int>::max())
      from[i] = 0;

  const StepSnapshots& kept = snapshots_;
  StepSnapshots snapshots(next.swarms.size(), opt_.keepBytes ? opt_.keepBytes : session_.limits().maxMemory / 4);
  RunOptions opt = opt_.run;
  std::vector<std::string> rerun;
  opt.resume = [&](size_t i, SwarmSpec& spec) -> size_t {
    const int f = from[i];
    // Steps before `f` kept their flies: put back the last of them still
    // kept (the budget may have let earlier ones go).
    const size_t want = f == std::numeric_limits<int>::max() ? spec.script.size() : size_t(f);
    const size_t k = kept.latestKept(i, want);
    // A copy without a script copies its source again whatever happens (it
    // costs a copy); it counts as re-run only when its source was.
    if (f != std::numeric_limits<int>::max() || (k < want && !spec.script.empty())) rerun.push_back(spec.style.name);
    if (k == 0) return 0;
    snapshots.keepPrefix(kept, i, k);
    spec.swarm = kept.after(i, k);
    return k;
  };
  opt.afterStep = [&](const SwarmSpec& spec, size_t) {
    const size_t i = size_t(&spec - next.swarms.data());
    snapshots.push(i, spec.swarm);
  };
  runScripts(session_, next, volumes, opt);
  std::swap(scene_, next);
  std::unique_ptr<SceneVolumes> previous;
  if (reloaded) {
    previous = std::move(volumes_);
    volumes_ = std::move(reloaded);
  }
  try {
    draw();
  } catch (...) {
    std::swap(scene_, next);
    if (previous) volumes_ = std::move(previous);
    throw;
  }
  if (previous) volumesJson_ = volumesState(scene_, *volumes_);
  snapshots_ = std::move(snapshots);
  rerun_ = rerun;
  seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void PreviewState::draw() {
  Scene& s = scene_;
  const int saved = s.visibility.resolution;
  if (opt_.resolution > 0) s.visibility.resolution = opt_.resolution;
  const View view = sceneViews(s, *volumes_).front();
  const Drawing d = renderView(session_, s, *volumes_, view, opt_.run.threads);
  s.visibility.resolution = saved;
  dots_ = d.dotCount();
  marks_ = d.markCount();
  marksPerSwarm_.assign(s.swarms.size(), 0);
  for (const Mark& m : d.marks.marks)
    for (size_t i = 0; i < s.swarms.size(); ++i)
      if (m.layer < d.layers.size() && d.layers[m.layer].name == s.swarms[i].style.name) ++marksPerSwarm_[i];
  svg_ = svgText(d);
  tiled_.clear();
  width_ = d.width;
  height_ = d.height;
  marksBin_ = marksBinary(d, view, volumes_->frame().windowExtent() * 0.5);
}

const std::string& PreviewState::tiledSvg() const {
  if (tiled_.empty()) tiled_ = vf::tiledSvg(svg_, width_, height_);
  return tiled_;
}

std::string PreviewState::tunedPath() const {
  fs::path p(path_);
  return (p.parent_path() / (p.stem().string() + ".tuned.toml")).string();
}

std::string PreviewState::tunedText() const {
  std::ostringstream o;
  o << "# Tuned in `volumeflies preview` from " << fs::path(path_).filename().string() << ".\n";
  if (!overrideList_.empty()) {
    o << "# Changed:";
    for (const auto& s : overrideList_) o << "\n#   " << s;
    o << "\n";
  }
  o << "\n" << sceneTable(text_, path_, overrideList_) << "\n";
  return tidyFloats(o.str());
}

std::string PreviewState::save(bool overwrite) {
  const std::string out = tunedPath();
  if (!overwrite && fs::exists(out)) badInput(out + ": exists already; save again with overwrite to replace it");
  writeFileAtomically(out, tunedText());
  return out;
}

std::vector<std::string> PreviewState::exportOutputs() {
  // Outputs go where the scene says, but never out of its folder.
  for (const auto& f : scene_.output.files) {
    const fs::path p = fs::path(f).lexically_normal();
    if (p.is_absolute() || p.empty() || *p.begin() == "..")
      badInput(path_ + ": [output] files: '" + f + "' leaves the scene's folder; the preview writes only inside it");
  }
  checkOutputPaths(scene_, opt_.run);
  const View view = sceneViews(scene_, *volumes_).front();
  const ViewVisibility seen = sceneVisibility(session_, scene_, *volumes_, view, opt_.run.threads);
  const Drawing d = visualise(session_, scene_, *volumes_, view, seen);
  const ParticleSource particles{volumes_->frame(), view, seen};
  return writeOutputs(session_, scene_, d, opt_.run, &particles);
}

}  // namespace vf
