// What the benchmark commands share: the default scan, the setup every one
// starts from, the peak memory, the median of repeated runs, running one
// behaviour to completion, and the report (JSON or a text table).
#pragma once
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstdarg>
#include <cstdio>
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
#include "core/parallel.h"
#include "volume/loaders/loaders.h"
#include "view/visibility.h"
#include "styles/visualiser.h"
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
inline Volume loadBenchVolume(Session& session, const std::string& given, std::string& file) {
  file = given.empty() ? defaultBenchVolume() : given;
  Progress& progress = session.progress();
  progress.begin("load " + file);
  LoadOptions options;
  options.limits = session.limits();
  Volume vol(loadVoxelData(file, options));
  progress.end("done");
  return vol;
}

// What every benchmark runs in: the command's session (its progress lines
// silenced when asked), the scan loaded and a RunContext on it with the
// threads resolved. Built in place: ctx refers to vol.
struct BenchSetup {
  Session& session;
  Progress& progress;
  std::string file;
  const Volume vol;
  RunContext ctx;

  BenchSetup(const BenchOptions& a, const Common& common, bool quiet)
      : session(common.session), progress(quietProgress(common.session, quiet)),
        vol(loadBenchVolume(session, a.volume, file)), ctx{session, vol} {
    ctx.threads = resolveThreads(a.threads);
  }
  BenchSetup(const BenchOptions& a, const Common& common) : BenchSetup(a, common, common.quiet) {}
  BenchSetup(const BenchSetup&) = delete;
  BenchSetup& operator=(const BenchSetup&) = delete;

  // Makes OpenCL the behaviours' default backend, on `device`.
  ComputeDevice* useOpenCL(const std::string& device) {
    ctx.device = device;
    ctx.backend = Backend::OpenCL;
    return acquireDevice(session, Backend::OpenCL, device);
  }

 private:
  // The quiet setting has to be in place before the scan's progress line.
  static Progress& quietProgress(Session& session, bool quiet) {
    session.progress().setQuiet(quiet);
    return session.progress();
  }
};

// The one view every drawing benchmark uses: from the side and a little
// above (the default scan's tree stands on a thin plate that a view from
// below would look through).
inline View benchView(const Page& page, const Volume& vol, double turnDeg = 0.0) {
  CameraSettings cs;
  cs.azimuthDeg = 180 + turnDeg;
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
  b->prepare(vol, ctx.session.limits());
  const auto start = Clock::now();
  b->init(swarm, ctx);
  while (!b->done()) b->step(swarm, ctx);
  return std::chrono::duration<double>(Clock::now() - start).count();
}

inline double secondsSince(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// A Table 6.1 set: the flies InitIsoBruteforce locates at step dx, then
// --floaters DistributeFloaters steps when asked for.
inline Swarm benchSet(const BenchOptions& a, double dx, BenchSetup& b, const std::string& name = "") {
  Swarm s;
  s.name = name;
  runBehaviour("InitIsoBruteforce", toml::table{{"iso", a.iso}, {"step", dx}}, s, b.vol, b.ctx);
  if (a.floaters > 0) runBehaviour("DistributeFloaters", toml::table{{"steps", a.floaters}}, s, b.vol, b.ctx);
  return s;
}

// printf into a string, for the tables' first lines.
#if defined(__GNUC__)
__attribute__((format(printf, 1, 2)))
#endif
inline std::string formatted(const char* format, ...) {
  va_list args, again;
  va_start(args, format);
  va_copy(again, args);
  const int n = std::vsnprintf(nullptr, 0, format, args);
  va_end(args);
  std::string out(size_t(std::max(n, 0)) + 1, '\0');
  std::vsnprintf(out.data(), out.size(), format, again);
  va_end(again);
  out.resize(size_t(std::max(n, 0)));
  return out;
}

// One heading of a text table, right-aligned in its column's width.
struct Heading {
  int width;
  const char* name;
};

// --json: `j` (benchJson()'s fields and the bench's own) with one object a row.
template <class Row, class ToJson>
void printBenchJson(Json j, const std::vector<Row>& rows, ToJson toJson) {
  j["rows"] = Json::array();
  for (const Row& r : rows) j["rows"].push_back(toJson(r));
  std::printf("%s\n", jsonText(j).c_str());
}

// The text report: the line naming the settings, the headings, a line a row
// (printRow prints it, its columns as wide as the headings) and the note
// below, when there is one.
template <class Row, class PrintRow>
void printBenchTable(const std::string& title, const std::vector<Heading>& headings, const std::vector<Row>& rows,
                     PrintRow printRow, const std::string& note = "") {
  std::printf("%s\n", title.c_str());
  for (size_t i = 0; i < headings.size(); ++i)
    std::printf(i ? " %*s" : "%*s", headings[i].width, headings[i].name);
  std::printf("\n");
  for (const Row& r : rows) printRow(r);
  if (!note.empty()) std::printf("%s\n", note.c_str());
}

// reference time / OpenCL time, 0 when either is missing.
inline double refRatio(double ref, double ocl) { return ocl > 0 && ref > 0 ? ref / ocl : 0.0; }

// One visualiser's marks for a filtering swarm in one view (no composition):
// what the hatching and contour benches time.
inline MarkList swarmMarks(Session& session, const Visualiser& vis, const Swarm& s, const View& view,
                           const Volume& vol, const ViewVisibility& seen) {
  SwarmStyle style;
  style.name = s.name;
  SwarmInView in{session, s, style, view, vol, &seen.labels[0], seen.cones[0]};
  in.spacing = seen.spacings[0];
  if (!seen.depths.empty()) in.depths = seen.depths[0].get();
  MarkList marks;
  vis.draw(in, marks);
  return marks;
}
// Their count.
inline size_t drawSwarmMarks(Session& session, const Visualiser& vis, const Swarm& s, const View& view,
                             const Volume& vol, const ViewVisibility& seen) {
  return swarmMarks(session, vis, s, view, vol, seen).size();
}

// The median time of drawSwarmMarks() over the runs; `marks` gets its count.
inline double timeSwarmMarks(int runs, Session& session, const Visualiser& vis, const Swarm& s, const View& view,
                             const Volume& vol, const ViewVisibility& seen, size_t& marks) {
  std::vector<double> times;
  for (int run = 0; run < runs; ++run) {
    const auto t0 = Clock::now();
    marks = drawSwarmMarks(session, vis, s, view, vol, seen);
    times.push_back(secondsSince(t0));
  }
  return median(times);
}

// What the one filtering swarm `s` shows in `view` at the default buffer,
// untimed (the drawing benches time what comes after); `visible` counts it.
inline ViewVisibility benchVisibility(const BenchSetup& b, const View& view, const Swarm& s, size_t& visible,
                                     bool keepDepths = false) {
  FilterSettings filter;
  filter.enabled = true;
  filter.keepDepths = keepDepths;
  ViewVisibility seen = computeVisibility({&s}, {filter}, view, BufferSettings{}, b.ctx.threads, {&b.vol, &b.session});
  for (uint8_t l : seen.labels[0]) visible += l == 1;
  return seen;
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
void addPlotBench(CLI::App* bench, Common& common);
void addViewBench(CLI::App* bench, Common& common);  // bench view (tools/cmd_bench_view.cpp)  // bench plot (tools/cmd_bench_plot.cpp)
// bench labels (tools/cmd_bench_labels.cpp), a subcommand of bench.
void addLabelsBench(CLI::App* bench, Common& common);

}  // namespace vf::cli
