// Scene subcommands: render (run a scene file), demo (the embedded default
// scene) and list (every behaviour and visualiser with its parameters).
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.h"
#include "core/error.h"
#include "json_output.h"
#include "core/limits.h"
#include "scene/runner.h"

namespace vf::cli {

namespace {

// Flies of swarm i the view shows (label 1: the first surface).
size_t seenFlies(const ViewVisibility& seen, size_t i) {
  size_t n = 0;
  for (uint8_t l : seen.labels[i]) n += l == 1;
  return n;
}

// "skin 20311 of 58367 seen, bone 4410 of 30112 seen, 1181x1181 buffer" or "no filtering".
std::string describeVisibility(const Scene& scene, const ViewVisibility& seen) {
  std::string out;
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    if (!scene.swarms[i].filter.enabled) continue;
    out += (out.empty() ? "" : ", ") + scene.swarms[i].style.name + " " + std::to_string(seenFlies(seen, i)) + " of " +
           std::to_string(seen.labels[i].size()) + " seen";
  }
  if (out.empty()) return "no swarm filters";
  return out + ", " + std::to_string(seen.width) + "x" + std::to_string(seen.height) + " ID buffer";
}

// "skin 20311 dots, bone 3120 dots, 1 layer each" or "... in 14 depth-interleaved layers".
std::string describeMarks(const Drawing& d) {
  std::vector<size_t> count(d.layers.size(), 0), runs(d.layers.size(), 0);
  for (const auto& m : d.marks.marks) ++count[m.layer];
  for (const auto& r : d.runs()) ++runs[r.layer];
  std::string out;
  size_t split = 0;
  for (size_t i = 0; i < d.layers.size(); ++i) {
    out += (i ? ", " : "") + d.layers[i].name + " " + std::to_string(count[i]) + " marks";
    split += runs[i] > 1;
  }
  if (split)
    out += "; depth order interleaves the swarms in " + std::to_string(d.runs().size()) +
           " layer groups ([output] interleave = true; false keeps one per swarm)";
  return out;
}

// "surface otsu:1 = 28.5 raw (Otsu: class 1 | 2 of 4 ...)": which iso-value
// each located swarm drew, so a cohort run says what a name came to.
std::string describeIsoValues(const Scene& scene) {
  std::string out;
  for (const auto& spec : scene.swarms)
    if (!spec.swarm.isoName.empty()) out += (out.empty() ? "iso " : ", ") + spec.style.name + " " + spec.swarm.isoName;
  return out;
}

// render --json: what was written and what it was drawn from.
Json renderSummary(const Scene& scene, const SceneVolumes& volumes, const ViewVisibility& seen,
                   const std::vector<std::string>& written) {
  Json j;
  j["files"] = written;
  j["volumes"] = Json::array();
  for (const auto& e : volumes.entries) {
    const Volume& v = e.volume;
    const auto range = v.rawRange();
    j["volumes"].push_back({{"name", e.name}, {"source", v.source()}, {"dims", {v.dims()[0], v.dims()[1], v.dims()[2]}},
                            {"spacing", {v.spacing()[0], v.spacing()[1], v.spacing()[2]}},
                            {"type", scalarName(v.type())}, {"range", {range[0], range[1]}}});
  }
  j["swarms"] = Json::array();
  for (size_t i = 0; i < scene.swarms.size(); ++i) {
    const auto& spec = scene.swarms[i];
    Json s{{"name", spec.style.name}, {"flies", spec.swarm.size()}};
    if (spec.swarm.isoNormalised >= 0) {
      s["iso_raw"] = volumes.of(spec).toRaw(spec.swarm.isoNormalised);
      s["iso"] = spec.swarm.isoName;
    }
    if (spec.filter.enabled && i < seen.labels.size()) s["seen"] = seenFlies(seen, i);
    j["swarms"].push_back(s);
  }
  return j;
}

void renderScene(Scene scene, const RenderArgs& a, const Common& common) {
  Session& session = common.session;
  Progress& progress = session.progress();
  progress.setQuiet(common.quiet);
  RunOptions opt = toRunOptions(a);
  // Resolve output paths first so a bad destination fails before the work.
  checkOutputPaths(scene, opt);
  const SceneVolumes volumes = loadSceneVolumes(session, scene, opt.threads);
  runScripts(session, scene, volumes, opt);
  const View view = sceneViews(scene, volumes).front();
  progress.begin("visibility");
  const ViewVisibility seen = sceneVisibility(session, scene, volumes, view, opt.threads);
  progress.end(describeVisibility(scene, seen));
  progress.begin("visualise");
  Drawing d = visualise(session, scene, volumes, view, seen);
  progress.end(describeMarks(d));
  progress.begin("write");
  const ParticleSource particles{volumes.frame(), view, seen};
  std::vector<std::string> notes;
  auto written = writeOutputs(session, scene, d, opt, &particles, &notes);
  std::string summary = std::to_string(written.size()) + " file(s)";
  for (const auto& n : notes) summary += "; " + n;
  const std::string isoValues = describeIsoValues(scene);
  if (!isoValues.empty()) summary += "; " + isoValues;
  progress.end(summary);
  if (a.json) {
    std::printf("%s\n", jsonText(renderSummary(scene, volumes, seen, written)).c_str());
    return;
  }
  for (const auto& w : written) std::printf("%s\n", w.c_str());
}

}  // namespace

RunOptions toRunOptions(const RenderArgs& a) {
  RunOptions opt;
  opt.outDir = a.out;
  opt.threads = a.threads;
  if (a.seed >= 0) opt.seed = uint64_t(a.seed);
  opt.backend = parseBackend(a.backend);
  opt.device = a.device;
  return opt;
}

void addComputeOptions(CLI::App* c, RenderArgs& a, Session& session) {
  c->add_option("--threads", a.threads, "worker threads (0 = all cores)")->check(CLI::Range(0, 256));
  c->add_option("--seed", a.seed, "override the scene's random seed")->check(CLI::Range(int64_t(0), INT64_MAX));
  c->add_option("--backend", a.backend, "per-particle kernels: auto (OpenCL if a device opens), opencl, reference")
      ->capture_default_str();
  c->add_option("--device", a.device, "OpenCL device: cpu, gpu, P:D or a name substring (docs/opencl.md)");
  addLimitOptions(c, session);
}

void addLimitOptions(CLI::App* c, Session& session) {
  c->add_option_function<std::string>(
      "--max-memory",
      [&session](const std::string& v) {
        ResourceLimits l = session.limits();
        l.maxMemory = parseByteSize(v, "--max-memory");
        session.setLimits(l);
      },
      "refuse (exit 2) any allocation sized by the input past this, e.g. 8G, 512M (default: half the RAM, " +
          formatBytes(double(physicalMemory() / 2)) + ")");
  c->add_option_function<uint64_t>(
      "--max-particles",
      [&session](uint64_t v) {
        ResourceLimits l = session.limits();
        l.maxParticles = v;
        session.setLimits(l);
      },
      "refuse (exit 2) a swarm of more flies than this (default " + std::to_string(kDefaultMaxParticles) + ")")
      ->check(CLI::Range(uint64_t(1), uint64_t(1) << 40));
}


void addRender(CLI::App& app, Common& common) {
  auto a = std::make_shared<RenderArgs>();
  auto* c = app.add_subcommand("render", "run a scene file's scripts and write its pictures (SVG, PDF, PNG) and flies (PLY)");
  c->add_option("SCENE", a->scene, "scene file (.toml); see docs/scene-format.md")->required();
  c->add_option("--out", a->out, "write the outputs into this folder instead of beside the scene");
  c->add_option("--set", a->set, "override a scene key, KEY.PATH=VALUE (TOML value), e.g. swarm.1.visualiser.threshold=0.8; repeatable");
  c->add_flag("--json", a->json, "print what was written and drawn (files, volumes, each swarm's iso-value and flies) as JSON");
  addComputeOptions(c, *a, common.session);
  c->callback([a, &common] { renderScene(parseSceneFile(a->scene, common.session.limits(), a->set), *a, common); });

  auto d = std::make_shared<RenderArgs>();
  auto* demo = app.add_subcommand("demo", "render the embedded default scene (phantom head) to SVG, PDF and PNG");
  demo->add_option("--out", d->out, "output folder")->capture_default_str();
  d->out = "out/demo";
  demo->add_flag("--print-scene", [](int64_t) { std::fputs(defaultSceneText().c_str(), stdout); throw CLI::Success(); },
                 "print the default scene file and exit");
  demo->add_option("--set", d->set, "override a key of the default scene, KEY.PATH=VALUE; repeatable");
  addComputeOptions(demo, *d, common.session);
  demo->callback([d, &common] { renderScene(parseSceneText(defaultSceneText(), "<default scene>", "", d->set), *d, common); });
}

void addList(CLI::App& app, Common&) {
  auto* c = app.add_subcommand("list", "behaviours and visualisers with their parameters and defaults");
  c->callback([] {
    auto show = [](const char* kind, const auto& registry) {
      std::printf("%s:\n", kind);
      for (const auto& [name, e] : registry.entries()) {
        std::printf("  %s — %s\n", name.c_str(), e.description.c_str());
        for (const auto& q : registry.parameters(name))
          std::printf("      %-18s %-10s default %-10s %s%s\n", q.key.c_str(), q.type.c_str(),
                      q.defaultValue.c_str(), q.range.empty() ? "" : ("range " + q.range + "; ").c_str(),
                      q.help.c_str());
      }
    };
    show("behaviours", behaviourRegistry());
    show("visualisers", visualiserRegistry());
  });
}

}  // namespace vf::cli
