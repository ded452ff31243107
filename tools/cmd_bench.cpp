// bench particles: reproduces the thesis's Table 6.1 on a 256³ scan — for
// each Δx the particle count, the feature-location time, 25 DistributeFloaters
// and 25 DistributeRandom steps, each on OpenCL and on the C++ reference in
// the same run (speed ratio reference/OpenCL), medians of several runs, and
// the peak memory. A command, not a test: the machines are shared and noisy.
#include <cmath>
#include <cstdio>
#include <memory>

#include <toml++/toml.h>

#include "bench_support.h"

namespace vf::cli {

namespace {

struct BenchArgs : BenchOptions {
  std::string device;
  uint64_t seed = 1;
  bool skipReference = false;
};

struct Row {
  double dx = 0, particles = 0, locate = 0, floaters = 0, floatersRef = 0, random = 0, randomRef = 0, peak = 0;
};

// One Δx: the median location time and 25 steps of each redistribution
// behaviour on both paths, all from the first run's located set.
Row measureRow(const BenchArgs& a, double dx, BenchSetup& b) {
  Row r;
  r.dx = dx;
  std::vector<double> tl, tf, tfr, tr, trr;
  Swarm located;
  auto steps25 = [&](const char* type, const char* backend, std::vector<double>& times) {
    Swarm s = located;
    times.push_back(runBehaviour(type, toml::table{{"steps", 25}, {"backend", backend}}, s, b.vol, b.ctx));
  };
  for (int run = 0; run < a.runs; ++run) {
    b.progress.begin("dx " + std::to_string(dx) + " run " + std::to_string(run + 1));
    Swarm s;
    tl.push_back(runBehaviour("InitIsoBruteforce", toml::table{{"iso", a.iso}, {"step", dx}}, s, b.vol, b.ctx));
    if (run == 0) located = s;
    steps25("DistributeFloaters", "opencl", tf);
    steps25("DistributeRandom", "opencl", tr);
    if (!a.skipReference) {
      steps25("DistributeFloaters", "reference", tfr);
      steps25("DistributeRandom", "reference", trr);
    }
    b.progress.end(std::to_string(located.size()) + " flies");
  }
  r.particles = double(located.size());
  r.locate = median(tl);
  r.floaters = median(tf);
  r.random = median(tr);
  r.floatersRef = median(tfr);
  r.randomRef = median(trr);
  r.peak = peakMb();
  return r;
}

void runBench(const BenchArgs& a, const Common& common) {
  BenchSetup b(a, common);
  b.ctx.seed = a.seed;
  ComputeDevice* dev = b.useOpenCL(a.device);
  std::vector<Row> rows;
  for (double dx : a.dx) rows.push_back(measureRow(a, dx, b));
  if (a.json) {
    Json j = benchJson(a, b.file, b.ctx.threads);
    j["device"] = dev->description();
    printBenchJson(j, rows, [](const Row& r) {
      return Json{{"dx", r.dx}, {"particles", std::llround(r.particles)}, {"locate_s", r.locate},
                  {"floaters25_s", r.floaters}, {"random25_s", r.random}, {"floaters25_ref_s", r.floatersRef},
                  {"random25_ref_s", r.randomRef}, {"ref_ratio", refRatio(r.floatersRef, r.floaters)},
                  {"ref_ratio_random", refRatio(r.randomRef, r.random)}, {"peak_mb", r.peak}};
    });
    return;
  }
  printBenchTable(
      formatted("volume %s, iso %s, median of %d runs, %d threads, OpenCL device %s", b.file.c_str(), a.iso.c_str(),
                a.runs, b.ctx.threads, dev->description().c_str()),
      {{8, "dx"}, {10, "particles"}, {9, "locate_s"}, {13, "floaters25_s"}, {9, "(ref x)"}, {12, "random25_s"},
       {9, "(ref x)"}, {9, "peak_mb"}},
      rows,
      [](const Row& r) {
        std::printf("%8g %10.0f %9.3f %13.3f %8.2fx %12.3f %8.2fx %9.0f\n", r.dx, r.particles, r.locate, r.floaters,
                    refRatio(r.floatersRef, r.floaters), r.random, refRatio(r.randomRef, r.random), r.peak);
      },
      "(ref x = C++ reference time / OpenCL time, measured in the same run; peak_mb = peak resident memory so far)");
}

}  // namespace

void addBench(CLI::App& app, Common& common) {
  auto* bench = app.add_subcommand("bench", "benchmarks (commands, not tests)");
  bench->require_subcommand(1);
  auto a = std::make_shared<BenchArgs>();
  auto* c = bench->add_subcommand("particles", "thesis Table 6.1: location and redistribution times per Δx");
  addBenchOptions(c, *a, "", "worker threads for the reference path (0 = all cores)");
  c->add_option("--seed", a->seed, "random seed for the behaviours")->capture_default_str();
  c->add_option("--device", a->device, "OpenCL device spec");
  c->add_flag("--skip-reference", a->skipReference, "time the OpenCL path only");
  c->callback([a, &common] { runBench(*a, common); });
  addVisibilityBench(bench, common);
  addStippleBench(bench, common);
  addSmoothingBench(bench, common);
  addHatchingBench(bench, common);
  addContourBench(bench, common);
  addPlotBench(bench, common);
  addViewBench(bench, common);
  addLabelsBench(bench, common);
  for (CLI::App* sub : bench->get_subcommands({})) addLimitOptions(sub, common.session);
}

}  // namespace vf::cli
