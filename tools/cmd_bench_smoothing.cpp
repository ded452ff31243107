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
#include "core/random.h"
#include "surface/smooth_field.h"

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
  b->prepare(vol, ctx.session.limits());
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

// --field as given, or its default: curvature when this build has the behaviour.
std::string fieldKind(const SmoothBenchArgs& a) {
  std::string field = a.field;
  if (field.empty()) field = behaviourRegistry().find("Curvature") ? "curvature" : "synthetic";
  if (field != "curvature" && field != "synthetic")
    badInput("bench smoothing: --field must be curvature or synthetic, got \"" + field + "\"");
  if (field == "curvature" && !behaviourRegistry().find("Curvature"))
    badInput("bench smoothing: --field curvature needs the Curvature behaviour, which this build lacks");
  return field;
}

// The largest angle between the two paths' d1 (as crosses, in degrees).
double agreementDeg(const Swarm& ocl, const Swarm& ref) {
  double worst = 0;
  for (size_t i = 0; i < ocl.size(); ++i) {
    double c;
    crossfield::closestOfCross(Vec3d(ocl.d1[i]), Vec3d(ref.d1[i]), Vec3d(ocl.normal[i]), &c);
    worst = std::max(worst, std::acos(std::min(1.0, c)) * 180.0 / M_PI);
  }
  return worst;
}

Row measureRow(const SmoothBenchArgs& a, double dx, const std::string& field, BenchSetup& b) {
  Row r;
  r.dx = dx;
  b.progress.begin("dx " + std::to_string(dx) + ": locate and field");
  Swarm located = benchSet(a, dx, b);
  if (field == "curvature") r.curvature = runBehaviour("Curvature", toml::table{}, located, b.vol, b.ctx);
  else syntheticField(located);
  b.progress.end(std::to_string(located.size()) + " flies");
  std::vector<double> t, tr;
  Swarm last, lastRef;
  for (int run = 0; run < a.runs; ++run) {
    b.progress.begin("dx " + std::to_string(dx) + " run " + std::to_string(run + 1));
    last = located;
    t.push_back(timeSmoothing("opencl", last, b.vol, b.ctx, r.figures));
    if (!a.skipReference) {
      lastRef = located;
      tr.push_back(timeSmoothing("reference", lastRef, b.vol, b.ctx, r.figuresRef));
    }
    b.progress.end("");
  }
  if (!a.skipReference) r.agreeMaxDeg = agreementDeg(last, lastRef);
  r.particles = double(located.size());
  r.neighbours = meanNeighbours(last, dx, b.ctx.threads);
  r.smooth = median(t);
  r.smoothRef = median(tr);
  r.peak = peakMb();
  return r;
}

void printReport(const SmoothBenchArgs& a, const BenchSetup& b, const std::string& field, ComputeDevice& dev,
                 const std::vector<Row>& rows) {
  if (a.json) {
    Json j = benchJson(a, b.file, b.ctx.threads);
    j["field"] = field;
    j["floaters"] = a.floaters;
    j["device"] = dev.description();
    printBenchJson(j, rows, [](const Row& r) {
      return Json{{"dx", r.dx}, {"particles", std::llround(r.particles)}, {"neighbours", r.neighbours},
                  {"curvature_s", r.curvature}, {"smooth25_s", r.smooth}, {"smooth25_ref_s", r.smoothRef},
                  {"smooth_ref_ratio", refRatio(r.smoothRef, r.smooth)}, {"agree_max_deg", r.agreeMaxDeg},
                  {"smoothness", r.figures}, {"peak_mb", r.peak}};
    });
    return;
  }
  printBenchTable(
      formatted("volume %s, iso %s, field %s, %d DistributeFloaters steps first, 25 SmoothField steps, median of %d "
                "runs, %d threads, OpenCL device %s",
                b.file.c_str(), a.iso.c_str(), field.c_str(), a.floaters, a.runs, b.ctx.threads,
                dev.description().c_str()),
      {{8, "dx"}, {10, "particles"}, {6, "nbrs"}, {12, "curvature_s"}, {11, "smooth25_s"}, {15, "smooth25_ref_s"},
       {9, "(ref x)"}, {10, "agree_deg"}, {17, "smoothness_deg"}, {8, "peak_mb"}},
      rows,
      [](const Row& r) {
        std::printf("%8g %10.0f %6.1f %12.3f %11.3f %15.3f %8.2fx %10.2g %8.2f -> %5.2f %8.0f\n", r.dx, r.particles,
                    r.neighbours, r.curvature, r.smooth, r.smoothRef, refRatio(r.smoothRef, r.smooth), r.agreeMaxDeg,
                    r.figures.empty() ? 0.0 : r.figures.front(), r.figures.empty() ? 0.0 : r.figures.back(), r.peak);
      },
      "(nbrs = mean neighbours per fly; ref x = C++ reference time / OpenCL time, same run; agree_deg = "
      "largest angle between the two paths' d1 after 25 steps; smoothness = ρ-weighted mean angle to the "
      "neighbours' field before -> after; peak_mb = peak resident memory so far)");
  if (!rows.empty()) {
    std::printf("smoothness per step at dx %g:", rows.back().dx);
    for (double f : rows.back().figures) std::printf(" %.2f", f);
    std::printf("\n");
  }
}

void runSmoothBench(const SmoothBenchArgs& a, const Common& common) {
  BenchSetup b(a, common, common.quiet || a.json);
  ComputeDevice* dev = b.useOpenCL(a.device);
  dev->kernel("smooth_field.cl", "smooth_field_step");  // built outside the timings
  const std::string field = fieldKind(a);
  std::vector<Row> rows;
  for (double dx : a.dx) rows.push_back(measureRow(a, dx, field, b));
  printReport(a, b, field, *dev, rows);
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
