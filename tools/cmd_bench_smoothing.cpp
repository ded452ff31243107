// bench smoothing: the FS column of the thesis's Table 6.1 on a 256³ scan —
// for each Δx, 25 SmoothField steps on OpenCL (`smooth25_s`) and on the C++
// reference (`smooth25_ref_s`) in the same run, their ratio
// (`smooth_ref_ratio` = reference / OpenCL), the smoothness figure before and
// after, how far the two paths' fields ended apart, and the peak memory. The
// times include SmoothField's init (neighbour grid and lists, initial field,
// upload). --floaters N redistributes the flies first, as scenes do.
//
// The field to smooth comes from the Curvature behaviour (--field curvature,
// the default when it is registered; its time is `curvature_s`, not part of
// smooth25_s), or is made up cheaply (--field synthetic): k1 = n × z turned
// by up to ±25° of per-fly noise, k2 = n × k1, ρ = 1. The cost of a step does
// not depend on the field's values. A command, not a test.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <memory>

#include "bench_support.h"
#include "compute/opencl.h"
#include "core/parallel.h"
#include "core/random.h"
#include "json_output.h"
#include "smoothing/smooth_field.h"

namespace vf::cli {

namespace {

struct SmoothBenchArgs : BenchOptions {
  std::string device, field;
  bool skipReference = false;
};

struct Row {
  double dx = 0, particles = 0, neighbours = 0, curvature = 0, smooth = 0, smoothRef = 0, peak = 0;
  double agreeMaxDeg = 0;
  std::vector<double> figures, figuresRef;
};

void syntheticField(Swarm& s) {
  s.fill(s.k1, Vec3f(0.0f));
  s.fill(s.k2, Vec3f(0.0f));
  s.fill(s.rho, 1.0f);
  for (size_t i = 0; i < s.size(); ++i) {
    const Vec3d n(s.normal[i]);
    const Vec3d t = crossfield::initialDirection(n.cross(Vec3d(0, 0, 1)), Vec3d(0.0), n);
    const double a = (2.0 * uniform01(11, 3, i) - 1.0) * 25.0 * M_PI / 180.0;
    const Vec3d k1 = t * std::cos(a) + n.cross(t) * std::sin(a);
    s.k1[i] = Vec3f(k1);
    s.k2[i] = Vec3f(n.cross(k1));
  }
}

// Runs SmoothField for 25 steps; returns seconds and fills the series.
double timeSmoothing(const std::string& backend, Swarm& s, const Volume& vol, RunContext& ctx,
                     std::vector<double>& figures) {
  toml::table t{{"steps", 25}, {"backend", backend}};
  Params p(&t, "bench", "SmoothField");
  auto b = makeBehaviour("SmoothField", p);
  b->prepare(vol);
  const auto start = Clock::now();
  b->init(s, ctx);
  while (!b->done()) b->step(s, ctx);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  figures = b->series()["smoothness"];
  return seconds;
}

// Mean neighbours per fly at SmoothField's default radius (√3·Δx).
double meanNeighbours(const Swarm& s, double dx, int threads) {
  SmoothFieldSettings st;
  st.radius = std::sqrt(3.0) * dx;
  CellGrid grid;
  grid.build(s.position, float(st.radius), threads);
  std::vector<Vec3f> unused;
  const auto r = smoothFieldStepReference(st, grid, s.position, s.normal, s.rho.values, s.d1.values, unused, threads,
                                          false);
  return s.size() ? double(r.pairs) / double(s.size()) : 0.0;
}

void runSmoothBench(const SmoothBenchArgs& a, const Common& common) {
  Progress progress(common.quiet || a.json);
  std::string file;
  const Volume vol = loadBenchVolume(a.volume, progress, file);
  RunContext ctx{vol};
  ctx.threads = resolveThreads(a.threads);
  ctx.device = a.device;
  ctx.backend = Backend::OpenCL;
  ComputeDevice* dev = acquireDevice(Backend::OpenCL, a.device);
  dev->kernel("smooth_field.cl", "smooth_field_step");  // build outside the timings
  std::string field = a.field;
  if (field.empty()) field = behaviourRegistry().find("Curvature") ? "curvature" : "synthetic";
  if (field != "curvature" && field != "synthetic")
    badInput("bench smoothing: --field must be curvature or synthetic, got \"" + field + "\"");
  if (field == "curvature" && !behaviourRegistry().find("Curvature"))
    badInput("bench smoothing: --field curvature needs the Curvature behaviour, which this build lacks");
  std::vector<Row> rows;
  for (double dx : a.dx) {
    Row r;
    r.dx = dx;
    progress.begin("dx " + std::to_string(dx) + ": locate and field");
    Swarm located;
    runBehaviour("InitIsoBruteforce", toml::table{{"iso", a.iso}, {"step", dx}}, located, vol, ctx);
    if (a.floaters > 0) runBehaviour("DistributeFloaters", toml::table{{"steps", a.floaters}}, located, vol, ctx);
    if (field == "curvature") r.curvature = runBehaviour("Curvature", toml::table{}, located, vol, ctx);
    else syntheticField(located);
    progress.end(std::to_string(located.size()) + " flies");
    std::vector<double> t, tr;
    Swarm last, lastRef;
    for (int run = 0; run < a.runs; ++run) {
      progress.begin("dx " + std::to_string(dx) + " run " + std::to_string(run + 1));
      last = located;
      t.push_back(timeSmoothing("opencl", last, vol, ctx, r.figures));
      if (!a.skipReference) {
        lastRef = located;
        tr.push_back(timeSmoothing("reference", lastRef, vol, ctx, r.figuresRef));
      }
      progress.end("");
    }
    if (!a.skipReference)
      for (size_t i = 0; i < last.size(); ++i) {
        double c;
        crossfield::closestOfCross(Vec3d(last.d1[i]), Vec3d(lastRef.d1[i]), Vec3d(last.normal[i]), &c);
        r.agreeMaxDeg = std::max(r.agreeMaxDeg, std::acos(std::min(1.0, c)) * 180.0 / M_PI);
      }
    r.particles = double(located.size());
    r.neighbours = meanNeighbours(last, dx, ctx.threads);
    r.smooth = median(t);
    r.smoothRef = median(tr);
    r.peak = peakMb();
    rows.push_back(r);
  }
  auto ratio = [](double ref, double ocl) { return ocl > 0 && ref > 0 ? ref / ocl : 0.0; };
  if (a.json) {
    Json j = benchJson(a, file, ctx.threads);
    j["field"] = field;
    j["floaters"] = a.floaters;
    j["device"] = dev->description();
    j["rows"] = Json::array();
    for (const Row& r : rows)
      j["rows"].push_back({{"dx", r.dx}, {"particles", std::llround(r.particles)}, {"neighbours", r.neighbours},
                           {"curvature_s", r.curvature}, {"smooth25_s", r.smooth}, {"smooth25_ref_s", r.smoothRef},
                           {"smooth_ref_ratio", ratio(r.smoothRef, r.smooth)}, {"agree_max_deg", r.agreeMaxDeg},
                           {"smoothness", r.figures}, {"peak_mb", r.peak}});
    std::printf("%s\n", jsonText(j).c_str());
    return;
  }
  std::printf("volume %s, iso %s, field %s, %d DistributeFloaters steps first, 25 SmoothField steps, median of %d runs, "
              "%d threads, OpenCL device %s\n",
              file.c_str(), a.iso.c_str(), field.c_str(), a.floaters, a.runs, ctx.threads, dev->description().c_str());
  std::printf("%8s %10s %6s %12s %11s %15s %9s %10s %17s %8s\n", "dx", "particles", "nbrs", "curvature_s",
              "smooth25_s", "smooth25_ref_s", "(ref x)", "agree_deg", "smoothness_deg", "peak_mb");
  for (const Row& r : rows)
    std::printf("%8g %10.0f %6.1f %12.3f %11.3f %15.3f %8.2fx %10.2g %8.2f -> %5.2f %8.0f\n", r.dx, r.particles,
                r.neighbours, r.curvature, r.smooth, r.smoothRef, ratio(r.smoothRef, r.smooth), r.agreeMaxDeg,
                r.figures.empty() ? 0.0 : r.figures.front(), r.figures.empty() ? 0.0 : r.figures.back(), r.peak);
  std::printf("(nbrs = mean neighbours per fly; ref x = C++ reference time / OpenCL time, same run; agree_deg = "
              "largest angle between the two paths' d1 after 25 steps; smoothness = ρ-weighted mean angle to the "
              "neighbours' field before -> after; peak_mb = peak resident memory so far)\n");
  if (!rows.empty()) {
    std::printf("smoothness per step at dx %g:", rows.back().dx);
    for (double f : rows.back().figures) std::printf(" %.2f", f);
    std::printf("\n");
  }
}

}  // namespace

void addSmoothingBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<SmoothBenchArgs>();
  auto* c = bench->add_subcommand("smoothing", "thesis Table 6.1 FS: 25 SmoothField steps per Δx, OpenCL vs reference");
  addBenchOptions(c, *a, "the field", "worker threads for the reference path (0 = all cores)");
  c->add_option("--field", a->field, "curvature (the Curvature behaviour, default when built in) or synthetic");
  c->add_option("--device", a->device, "OpenCL device spec");
  c->add_flag("--skip-reference", a->skipReference, "time the OpenCL path only");
  c->callback([a, &common] { runSmoothBench(*a, common); });
}

}  // namespace vf::cli
