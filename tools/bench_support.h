// What the benchmark commands share: the default scan, the peak memory, the
// median of repeated runs, and running one behaviour to completion.
#pragma once
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <toml++/toml.h>

#include "behaviours/behaviour.h"
#include "commands.h"
#include "json_output.h"
#include "core/error.h"
#include "volume/loaders/loaders.h"
#include "visibility/visibility.h"
#include "visualisers/visualiser.h"
#include "volume/volume.h"

namespace vf::cli {

// The options every benchmark takes: the scan, the iso-value, the location
// steps, the repeat count, the threads and JSON output.
struct BenchOptions {
  std::string volume, iso = "50";
  std::vector<double> dx{0.02, 0.01, 0.005, 0.0025};
  int runs = 3, threads = 0, floaters = 0;
  bool json = false;
};

// Adds them to `c`; --floaters only when `floatersBefore` names what the
// DistributeFloaters steps come before ("drawing", "splatting", ...).
inline void addBenchOptions(CLI::App* c, BenchOptions& o, const std::string& floatersBefore,
                            const std::string& threads = "worker threads (0 = all cores)",
                            const std::string& runs = "runs per figure; the median is reported") {
  c->add_option("--volume", o.volume, "256³ scan (default ../shared/data/bonsai.vti)");
  c->add_option("--iso", o.iso, "iso-value (raw, \"N%\" or \"N normalised\")")->capture_default_str();
  c->add_option("--dx", o.dx, "location steps Δx")->capture_default_str();
  c->add_option("--runs", o.runs, runs)->check(CLI::Range(1, 50))->capture_default_str();
  if (!floatersBefore.empty())
    c->add_option("--floaters", o.floaters,
                  "DistributeFloaters steps before " + floatersBefore + " (0 = the brute-force set)")
        ->capture_default_str();
  c->add_option("--threads", o.threads, threads);
  c->add_flag("--json", o.json, "machine-readable output");
}

inline std::string defaultBenchVolume() {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("VF_SHARED_DATA")) candidates.push_back(fs::path(env) / "bonsai.vti");
  std::error_code ec;
  fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  // build/volumeflies → <project>/../shared/data
  if (!ec) candidates.push_back(exe.parent_path().parent_path().parent_path() / "shared/data/bonsai.vti");
  candidates.push_back(fs::path("../shared/data/bonsai.vti"));
  for (const auto& c : candidates)
    if (fs::exists(c)) return c.lexically_normal().string();
  badInput("bench: the default scan ../shared/data/bonsai.vti was not found; give --volume FILE");
}

// The scan a benchmark runs on (`given`, or the default), loaded with a progress line.
inline Volume loadBenchVolume(const std::string& given, Progress& progress, std::string& file) {
  file = given.empty() ? defaultBenchVolume() : given;
  progress.begin("load " + file);
  Volume vol(loadVoxelData(file));
  progress.end("done");
  return vol;
}

// The one view every drawing benchmark uses: from the side and a little
// above (the default scan's tree stands on a thin plate that a view from
// below would look through).
inline View benchView(const Page& page, const Volume& vol) {
  CameraSettings cs;
  cs.azimuthDeg = 180;
  cs.elevationDeg = 20;
  return makeView("bench", cs, page, vol);
}

// The JSON fields every benchmark's output starts with.
inline Json benchJson(const BenchOptions& a, const std::string& file, int threads) {
  Json j;
  j["volume"] = file;
  j["iso"] = a.iso;
  j["runs"] = a.runs;
  j["threads"] = threads;
  return j;
}

inline double peakMb() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_maxrss) / 1024.0;
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

// Runs one behaviour to completion on `swarm`, returning seconds.
inline double runBehaviour(const std::string& type, toml::table t, Swarm& swarm, const Volume& vol, RunContext& ctx) {
  Params p(&t, "bench", type);
  auto b = makeBehaviour(type, p);
  b->prepare(vol);
  const auto start = Clock::now();
  b->init(swarm, ctx);
  while (!b->done()) b->step(swarm, ctx);
  return std::chrono::duration<double>(Clock::now() - start).count();
}

inline double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// One visualiser's marks for a filtering swarm in one view (no composition):
// what the hatching and contour benches time.
inline size_t drawSwarmMarks(const Visualiser& vis, const Swarm& s, const View& view, const Volume& vol,
                             const ViewVisibility& seen) {
  SwarmStyle style;
  style.name = s.name;
  SwarmInView in{s, style, view, vol, &seen.labels[0], seen.cones[0]};
  in.spacing = seen.spacings[0];
  MarkList marks;
  vis.draw(in, marks);
  return marks.size();
}

// bench visibility (tools/cmd_bench_visibility.cpp), a subcommand of bench.
void addVisibilityBench(CLI::App* bench, Common& common);
// bench stipple (tools/cmd_bench_stipple.cpp), a subcommand of bench.
void addStippleBench(CLI::App* bench, Common& common);
// bench smoothing (tools/cmd_bench_smoothing.cpp), a subcommand of bench.
void addSmoothingBench(CLI::App* bench, Common& common);
// bench hatching (tools/cmd_bench_hatching.cpp), a subcommand of bench.
void addHatchingBench(CLI::App* bench, Common& common);
// bench contours (tools/cmd_bench_contours.cpp), a subcommand of bench.
void addContourBench(CLI::App* bench, Common& common);

}  // namespace vf::cli
