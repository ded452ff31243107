// bench labels (issue 20 §7): what a derived label surface costs against an
// iso-surface of the scan with about as many flies, side by side in one run.
// Both go through the scene path a user's scene takes: the scene as TOML
// text (parseSceneText), its volumes by loadSceneVolumes, its script
// (InitIsoBruteforce, then 25 DistributeFloaters steps on OpenCL) by
// runScripts, each script step timed from RunOptions::afterStep (the
// runner's own progress timing of that step). Two scenes: the scan's, and
// the label map's with the surface derived from it, so the resident memory
// can be read after the first volume and again after the second.
//
// Defaults are synthetic: the phantom head at 256³, skin at iso 40 against
// the derived surface of the head-labels label "skin" (--tissue bone: iso
// 200 against "bone"), steps chosen so both have about 700k flies. Times are
// medians of --repeat runs, the iso and label scenes alternating so both see
// the same load. A command, not a test: the machines are shared and noisy.
//
// The region row: a swarm on the scan restricted by a
// [swarm.region] of the label map (default the label "brain", the size of
// the cortex), located in the region's box, against the same swarm located
// over the whole volume; its goal is location time over the whole's at
// most 1.3 times the region box's share of the volume.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>

#include "bench_support.h"
#include "scene/runner.h"
#include "scene/scene_volumes.h"

namespace vf::cli {

namespace {

struct LabelBenchArgs : BenchOptions {
  std::string tissue = "skin", labelMap, device, smoothing = "constrained";
  std::vector<std::string> labels;
  int size = 256;
  double isoStep = 0, labelStep = 0, smooth = 1.0;
  uint64_t seed = 1;
  // The region row: its swarm's iso-value on the scan, step, region labels and margin.
  std::string regionIso = "168";
  std::vector<std::string> regionLabels{"brain"};
  double regionStep = 0.0015, regionMargin = 0.0;
  bool regionOnly = false;
};

// A tissue of the phantom head: its iso-value on the scan, its label, and
// the location steps that give both surfaces about 700k flies (measured at
// 256³; the brute-force count hardly depends on the size). The label "skin"
// is all soft tissue, so its surface also lines the skull, the brain and the
// airways: at one step it has 1.7 times the flies of iso 40.
struct Tissue {
  const char* name;
  const char* iso;
  double isoStep, labelStep;
};
constexpr Tissue kTissues[] = {{"skin", "40", 0.002, 0.0026}, {"bone", "200", 0.00225, 0.00225}};

const Tissue& tissueOf(const std::string& name) {
  for (const Tissue& t : kTissues)
    if (name == t.name) return t;
  badInput("bench labels: --tissue must be skin or bone, got \"" + name + "\"");
}

// A TOML basic string.
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", unsigned(c));
      out += buf;
      continue;
    }
    out += c;
  }
  return out + "\"";
}

std::string number(double v) {
  std::ostringstream o;
  o.precision(17);
  o << v;
  return o.str();
}

// The swarm every scene runs: locate at `step`, 25 floater steps, drawn by
// nothing (no output is written).
std::string swarmText(const std::string& name, const std::string& volume, const std::string& iso, double step) {
  return "[[swarm]]\nname = " + quoted(name) + "\nvolume = " + quoted(volume) +
         "\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = " + quoted(iso) + "\nstep = " + number(step) +
         "\n[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 25\n[swarm.visualiser]\ntype = \"Dots\"\n";
}

std::string sourceText(const std::string& file, int size, const char* phantom) {
  return file.empty() ? "phantom = \"" + std::string(phantom) + "\"\nsize = " + std::to_string(size) + "\n"
                      : "file = " + quoted(file) + "\n";
}

std::string sceneHead(uint64_t seed) {
  return "seed = " + std::to_string(seed) + "\n[output]\nfiles = [\"bench-labels.svg\"]\n";
}

std::string isoSceneText(const LabelBenchArgs& a, double step) {
  return sceneHead(a.seed) + "[[volume]]\nname = \"scan\"\n" + sourceText(a.volume, a.size, "head") +
         swarmText("iso", "scan", a.iso, step);
}

// Label values as TOML integers, names as strings: "[2, \"brain\"]".
std::string labelList(const std::vector<std::string>& labels) {
  std::string select;
  for (const auto& l : labels) {
    char* end = nullptr;
    std::strtoll(l.c_str(), &end, 10);
    select += (select.empty() ? "" : ", ") + (!l.empty() && *end == '\0' ? l : quoted(l));
  }
  return "[" + select + "]";
}

// The region row's scene: the scan and the label map, one swarm located on
// the scan, with the region or (`region` false) over the whole volume.
std::string regionSceneText(const LabelBenchArgs& a, bool region) {
  std::string t = sceneHead(a.seed) + "[[volume]]\nname = \"scan\"\n" + sourceText(a.volume, a.size, "head") +
                  "[[volume]]\nname = \"labels\"\nkind = \"labels\"\n" + sourceText(a.labelMap, a.size, "head-labels") +
                  "[[swarm]]\nname = \"region\"\nvolume = \"scan\"\n";
  if (region)
    t += "[swarm.region]\nvolume = \"labels\"\nlabels = " + labelList(a.regionLabels) + "\nmargin_mm = " +
         number(a.regionMargin) + "\n";
  return t + "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = " + quoted(a.regionIso) +
         "\nstep = " + number(a.regionStep) + "\n[swarm.visualiser]\ntype = \"Dots\"\n";
}

std::string labelSceneText(const LabelBenchArgs& a, double step) {
  const std::string select = labelList(a.labels);
  return sceneHead(a.seed) + "[[volume]]\nname = \"labels\"\nkind = \"labels\"\n" +
         sourceText(a.labelMap, a.size, "head-labels") + "[[volume]]\nname = \"surface\"\nfrom = \"labels\"\nlabels = " +
         select + "\nsmooth = " + number(a.smooth) + "\nsmoothing = " + quoted(a.smoothing) + "\n" +
         swarmText("label", "surface", "0.5 normalised", step);
}

Scene parseBenchScene(const std::string& text, const std::string& name) {
  return parseSceneText(text, name, std::filesystem::current_path().string());
}

// Resident memory now (VmRSS) and at its peak so far (VmHWM), in bytes.
struct Memory {
  double rss = 0, hwm = 0;
};

Memory memoryNow() {
  Memory m;
  std::ifstream in("/proc/self/status");
  std::string line;
  while (std::getline(in, line)) {
    double* to = line.rfind("VmRSS:", 0) == 0 ? &m.rss : line.rfind("VmHWM:", 0) == 0 ? &m.hwm : nullptr;
    if (to) *to = std::strtod(line.c_str() + 6, nullptr) * 1024.0;  // "VmRSS:   123456 kB"
  }
  return m;
}

struct Row {
  std::string surface;
  double step = 0, flies = 0, locate = 0, floaters = 0;
  std::vector<double> locates, floaterTimes;
  double total() const { return locate + floaters; }
};

// One run of a scene's script on its loaded volumes: the location and the
// 25 floater steps, each timed by the runner (begin to end of the step).
void runOnce(const std::string& text, const std::string& name, const SceneVolumes& volumes, const LabelBenchArgs& a,
             Session& session, Row& row) {
  Scene scene = parseBenchScene(text, name);
  RunOptions opt;
  opt.threads = a.threads;
  opt.seed = a.seed;
  opt.backend = Backend::OpenCL;
  opt.device = a.device;
  opt.afterStep = [&](const SwarmSpec& spec, size_t step) {
    const double seconds = session.progress().lastSeconds();
    if (step == 0) {
      row.locates.push_back(seconds);
      row.flies = double(spec.swarm.size());
    } else {
      row.floaterTimes.push_back(seconds);
    }
  };
  runScripts(session, scene, volumes, opt);
}

double ratio(const Row& label, const Row& iso) { return iso.total() > 0 ? label.total() / iso.total() : 0.0; }

// The region row: the location in the region's box against the whole
// volume's, medians of --repeat alternating runs on one set of volumes.
struct RegionRow {
  double wholeS = 0, regionS = 0, wholeFlies = 0, regionFlies = 0, boxShare = 0;
  double located = 0, walkedShare = 0;  // the region's location: flies before the region removed any, lattice walked
  std::vector<double> wholeRuns, regionRuns;
  double timeShare() const { return wholeS > 0 ? regionS / wholeS : 0.0; }
};

RegionRow runRegionRow(const LabelBenchArgs& a, Session& session, int threads) {
  const std::string wholeText = regionSceneText(a, false), regionText = regionSceneText(a, true);
  Scene loaded = parseBenchScene(regionText, "bench-labels-region.toml");
  const SceneVolumes volumes = loadSceneVolumes(session, loaded, threads);
  RegionRow r;
  auto once = [&](const std::string& text, std::vector<double>& times, double& flies, double* share) {
    Scene scene = parseBenchScene(text, "bench-labels-region.toml");
    RunOptions opt;
    opt.threads = a.threads;
    opt.seed = a.seed;
    opt.afterStep = [&](const SwarmSpec& spec, size_t) {
      times.push_back(session.progress().lastSeconds());
      flies = double(spec.swarm.size());
      if (share) {
        const Vec3d e = volumes.frame().windowExtent();
        *share = spec.within ? spec.within->volume() / (e[0] * e[1] * e[2]) : 1.0;
        // The report: "N flies at iso ...; walked W of T lattice points ...".
        const std::string rep = spec.script[0].behaviour->report();
        r.located = std::strtod(rep.c_str(), nullptr);
        const auto at = rep.find("; walked ");
        double walked = 0, points = 0;
        if (at != std::string::npos && std::sscanf(rep.c_str() + at, "; walked %lf of %lf", &walked, &points) == 2 &&
            points > 0)
          r.walkedShare = walked / points;
      }
    };
    runScripts(session, scene, volumes, opt);
  };
  for (int run = 0; run < a.runs; ++run) {
    once(wholeText, r.wholeRuns, r.wholeFlies, nullptr);
    once(regionText, r.regionRuns, r.regionFlies, &r.boxShare);
  }
  r.wholeS = median(r.wholeRuns);
  r.regionS = median(r.regionRuns);
  return r;
}

void addRegionJson(Json& j, const LabelBenchArgs& a, const RegionRow& region) {
  j["region_labels"] = a.regionLabels;
  j["region_iso"] = a.regionIso;
  j["region_step"] = a.regionStep;
  j["region_margin_mm"] = a.regionMargin;
  j["region_whole_flies"] = std::llround(region.wholeFlies);
  j["region_flies"] = std::llround(region.regionFlies);
  j["region_whole_locate_s"] = region.wholeS;
  j["region_locate_s"] = region.regionS;
  j["region_whole_locate_runs_s"] = region.wholeRuns;
  j["region_locate_runs_s"] = region.regionRuns;
  j["region_box_share"] = region.boxShare;
  j["region_located_flies"] = std::llround(region.located);
  j["region_walked_share"] = region.walkedShare;
  j["region_time_share"] = region.timeShare();
  j["region_goal"] = 1.3 * region.boxShare;
}

void printRegion(const LabelBenchArgs& a, const std::string& map, const RegionRow& region) {
  std::string regionName = "region";
  for (const auto& l : a.regionLabels) regionName += " " + l;
  std::printf("location at iso %s, step %g: over the whole volume against in the region's box (label map %s)\n",
              a.regionIso.c_str(), a.regionStep, map.c_str());
  std::printf("%16s %9s %9s %9s %9s\n", "located", "flies", "kept", "lattice", "locate_s");
  std::printf("%16s %9.0f %9.0f %9.3f %9.3f\n", "whole volume", region.wholeFlies, region.wholeFlies, 1.0, region.wholeS);
  std::printf("%16s %9.0f %9.0f %9.3f %9.3f\n", regionName.c_str(), region.located, region.regionFlies,
              region.walkedShare, region.regionS);
  std::printf("region_time_share = %.3f, region_box_share = %.3f: goal time share <= 1.3 x box share = %.3f (%s)\n",
              region.timeShare(), region.boxShare, 1.3 * region.boxShare,
              region.timeShare() <= 1.3 * region.boxShare ? "met" : "not met");
}

void runLabelBench(LabelBenchArgs a, const Common& common) {
  const Tissue& tissue = tissueOf(a.tissue);
  if (a.iso.empty()) a.iso = tissue.iso;
  if (a.labels.empty()) a.labels = {tissue.name};
  if (a.isoStep <= 0) a.isoStep = tissue.isoStep;
  if (a.labelStep <= 0) a.labelStep = tissue.labelStep;
  Session& session = common.session;
  Progress& progress = session.progress();
  progress.setQuiet(common.quiet);
  const int threads = resolveThreads(a.threads);
  const std::string map = a.labelMap.empty() ? "phantom:head-labels " + std::to_string(a.size) : a.labelMap;
  if (a.regionOnly) {
    const RegionRow region = runRegionRow(a, session, threads);
    if (a.json) {
      Json j = benchJson(a, a.volume.empty() ? "phantom:head " + std::to_string(a.size) : a.volume, threads);
      j["label_map"] = map;
      addRegionJson(j, a, region);
      std::printf("%s\n", jsonText(j).c_str());
    } else {
      printRegion(a, map, region);
    }
    return;
  }
  // The device first, so its start-up is in the baseline, not the volumes.
  ComputeDevice* dev = acquireDevice(session, Backend::OpenCL, a.device);
  const std::string isoText = isoSceneText(a, a.isoStep), labelText = labelSceneText(a, a.labelStep);
  const Memory before = memoryNow();
  Scene isoScene = parseBenchScene(isoText, "bench-labels-iso.toml");
  const SceneVolumes isoVolumes = loadSceneVolumes(session, isoScene, threads);
  const Memory afterFirst = memoryNow();
  Scene labelScene = parseBenchScene(labelText, "bench-labels-label.toml");
  const SceneVolumes labelVolumes = loadSceneVolumes(session, labelScene, threads);
  std::vector<double> derive{progress.lastSeconds()};  // the last volume loaded: the derived one
  const Memory afterSecond = memoryNow();

  Row iso, label;
  iso.surface = "iso " + a.iso;
  label.surface = "label";
  for (const auto& l : a.labels) label.surface += " " + l;
  iso.step = a.isoStep;
  label.step = a.labelStep;
  for (int run = 0; run < a.runs; ++run) {
    runOnce(isoText, "bench-labels-iso.toml", isoVolumes, a, session, iso);
    runOnce(labelText, "bench-labels-label.toml", labelVolumes, a, session, label);
  }
  const Memory afterRuns = memoryNow();
  // The derivation again, each time through the whole label scene's load.
  for (int run = 1; run < a.runs; ++run) {
    const SceneVolumes again = loadSceneVolumes(session, labelScene, threads);
    derive.push_back(progress.lastSeconds());
  }
  for (Row* r : {&iso, &label}) {
    r->locate = median(r->locates);
    r->floaters = median(r->floaterTimes);
  }
  // Last, so the memory figures above are those of the two scenes alone.
  const RegionRow region = runRegionRow(a, session, threads);
  const double deriveS = median(derive), over = ratio(label, iso);
  const double firstBytes = isoVolumes[0].bytes(), secondBytes = labelVolumes[1].bytes();
  const double mapBytes = labelVolumes[0].bytes() + double(labelVolumes.entries[0].labels->data.values.size()) * 4.0;
  const double growth = afterSecond.rss - afterFirst.rss;
  const double countGap = iso.flies > 0 ? std::fabs(label.flies - iso.flies) / iso.flies : 0.0;
  const std::string scan = a.volume.empty() ? "phantom:head " + std::to_string(a.size) : a.volume;
  if (a.json) {
    Json j = benchJson(a, scan, threads);
    j["label_map"] = map;
    j["labels"] = a.labels;
    j["smoothing"] = a.smoothing;
    j["smooth"] = a.smooth;
    j["device"] = dev->description();
    j["iso_step"] = a.isoStep;
    j["label_step"] = a.labelStep;
    j["iso_flies"] = std::llround(iso.flies);
    j["label_flies"] = std::llround(label.flies);
    j["iso_locate_s"] = iso.locate;
    j["iso_floaters25_s"] = iso.floaters;
    j["label_locate_s"] = label.locate;
    j["label_floaters25_s"] = label.floaters;
    j["label_derive_s"] = deriveS;
    j["label_over_iso"] = over;
    j["first_volume_bytes"] = firstBytes;
    j["second_volume_bytes"] = secondBytes;
    j["label_map_bytes"] = mapBytes;
    j["rss_before"] = before.rss;
    j["rss_after_first"] = afterFirst.rss;
    j["rss_after_second"] = afterSecond.rss;
    j["second_volume_rss_growth"] = growth;
    j["hwm_after_first"] = afterFirst.hwm;
    j["hwm_after_second"] = afterSecond.hwm;
    j["rss_after_runs"] = afterRuns.rss;
    j["hwm_after_runs"] = afterRuns.hwm;
    addRegionJson(j, a, region);
    printBenchJson(j, std::vector<Row>{iso, label}, [](const Row& r) {
      return Json{{"surface", r.surface}, {"step", r.step}, {"flies", std::llround(r.flies)},
                  {"locate_s", r.locate}, {"floaters25_s", r.floaters}, {"locate_runs_s", r.locates},
                  {"floaters25_runs_s", r.floaterTimes}};
    });
    return;
  }
  auto mb = [](double bytes) { return bytes / 1048576.0; };
  printBenchTable(
      formatted("scan %s against label map %s (smoothing %s, smooth %g), median of %d runs, %d threads, OpenCL "
                "device %s",
                scan.c_str(), map.c_str(), a.smoothing.c_str(), a.smooth, a.runs, threads, dev->description().c_str()),
      {{16, "surface"}, {8, "step"}, {9, "flies"}, {9, "locate_s"}, {13, "floaters25_s"}, {8, "total_s"}},
      std::vector<Row>{iso, label},
      [](const Row& r) {
        std::printf("%16s %8g %9.0f %9.3f %13.3f %8.3f\n", r.surface.c_str(), r.step, r.flies, r.locate, r.floaters,
                    r.total());
      },
      formatted("label_over_iso = %.3f (goal <= 1.3); fly counts %.1f%% apart; label_derive_s = %.3f", over,
                100.0 * countGap, deriveS));
  std::printf("memory (MB)          volume   VmRSS   VmHWM\n");
  std::printf("before                    -  %6.0f  %6.0f\n", mb(before.rss), mb(before.hwm));
  std::printf("after the scan       %6.0f  %6.0f  %6.0f\n", mb(firstBytes), mb(afterFirst.rss), mb(afterFirst.hwm));
  std::printf("after the labels     %6.0f  %6.0f  %6.0f  (derived volume; the label map holds %.0f more)\n",
              mb(secondBytes), mb(afterSecond.rss), mb(afterSecond.hwm), mb(mapBytes));
  std::printf("after the runs            -  %6.0f  %6.0f\n", mb(afterRuns.rss), mb(afterRuns.hwm));
  std::printf("second_volume_rss_growth = %.0f MB\n", mb(growth));
  if (countGap > 0.10) std::printf("note: the fly counts differ by more than 10%%: adjust --iso-step or --label-step\n");
  std::printf("\n");
  printRegion(a, map, region);
}

}  // namespace

void addLabelsBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<LabelBenchArgs>();
  a->iso.clear();
  auto* c = bench->add_subcommand("labels", "a derived label surface against an iso-surface with as many flies: "
                                            "location, 25 DistributeFloaters, derivation time and memory");
  c->add_option("--tissue", a->tissue, "skin (iso 40) or bone (iso 200) of the phantom head")->capture_default_str();
  c->add_option("--size", a->size, "phantom resolution (voxels per side)")->check(CLI::Range(16, 1024))->capture_default_str();
  c->add_option("--volume", a->volume, "scan instead of the phantom head");
  c->add_option("--label-map", a->labelMap, "label map instead of the phantom head-labels");
  c->add_option("--iso", a->iso, "the scan's iso-value (default the tissue's)");
  c->add_option("--labels", a->labels, "label names or values to derive the surface of (default the tissue)");
  c->add_option("--iso-step", a->isoStep, "location step on the scan (default the tissue's, ~700k flies at 256³)");
  c->add_option("--label-step", a->labelStep, "location step on the derived surface (default the tissue's)");
  c->add_option("--smooth", a->smooth, "the derived volume's smooth (sigma, voxels)")->capture_default_str();
  c->add_option("--smoothing", a->smoothing, "constrained or blur")->capture_default_str();
  c->add_option("--repeat,--runs", a->runs, "runs per figure; the median is reported")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  c->add_option("--threads", a->threads, "worker threads (0 = all cores)");
  c->add_option("--seed", a->seed, "the scenes' seed")->capture_default_str();
  c->add_option("--region-iso", a->regionIso, "the region row's iso-value on the scan")->capture_default_str();
  c->add_option("--region-labels", a->regionLabels, "the region row's [swarm.region] labels")->capture_default_str();
  c->add_option("--region-step", a->regionStep, "the region row's location step")->capture_default_str();
  c->add_option("--region-margin", a->regionMargin, "the region's margin_mm")->capture_default_str();
  c->add_flag("--region-only", a->regionOnly, "only the region row");
  c->add_option("--device", a->device, "OpenCL device spec");
  c->add_flag("--json", a->json, "machine-readable output");
  c->callback([a, &common] { runLabelBench(*a, common); });
}

}  // namespace vf::cli
