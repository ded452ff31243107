// bench particles: reproduces the thesis's Table 6.1 on a 256³ scan — for
// each Δx the particle count, the feature-location time, 25 DistributeFloaters
// and 25 DistributeRandom steps, each on OpenCL and on the C++ reference in
// the same run (speed ratio reference/OpenCL), medians of several runs, and
// the peak memory. A command, not a test: the machines are shared and noisy.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>

#include <toml++/toml.h>

#include "commands.h"
#include "core/error.h"
#include "core/parallel.h"
#include "bench_support.h"
#include "json_output.h"
#include "behaviours/behaviour.h"
#include "volume/loaders/loaders.h"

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

void runBench(const BenchArgs& a, const Common& common) {
  Progress progress(common.quiet);
  std::string file;
  const Volume vol = loadBenchVolume(a.volume, progress, file);
  RunContext ctx{vol};
  ctx.threads = resolveThreads(a.threads);
  ctx.seed = a.seed;
  ctx.device = a.device;
  ctx.backend = Backend::OpenCL;
  ComputeDevice* dev = acquireDevice(Backend::OpenCL, a.device);
  std::vector<Row> rows;
  for (double dx : a.dx) {
    Row r;
    r.dx = dx;
    std::vector<double> tl, tf, tfr, tr, trr;
    Swarm located;
    for (int run = 0; run < a.runs; ++run) {
      progress.begin("dx " + std::to_string(dx) + " run " + std::to_string(run + 1));
      Swarm s;
      tl.push_back(runBehaviour("InitIsoBruteforce", toml::table{{"iso", a.iso}, {"step", dx}}, s, vol, ctx));
      if (run == 0) located = s;
      Swarm f = located, fr = located, w = located, wr = located;
      tf.push_back(runBehaviour("DistributeFloaters", toml::table{{"steps", 25}, {"backend", "opencl"}}, f, vol, ctx));
      tr.push_back(runBehaviour("DistributeRandom", toml::table{{"steps", 25}, {"backend", "opencl"}}, w, vol, ctx));
      if (!a.skipReference) {
        tfr.push_back(runBehaviour("DistributeFloaters", toml::table{{"steps", 25}, {"backend", "reference"}}, fr, vol, ctx));
        trr.push_back(runBehaviour("DistributeRandom", toml::table{{"steps", 25}, {"backend", "reference"}}, wr, vol, ctx));
      }
      progress.end(std::to_string(located.size()) + " flies");
    }
    r.particles = double(located.size());
    r.locate = median(tl);
    r.floaters = median(tf);
    r.random = median(tr);
    r.floatersRef = median(tfr);
    r.randomRef = median(trr);
    r.peak = peakMb();
    rows.push_back(r);
  }
  auto ratio = [](double ref, double ocl) { return ocl > 0 && ref > 0 ? ref / ocl : 0.0; };
  if (a.json) {
    Json j = benchJson(a, file, ctx.threads);
    j["device"] = dev->description();
    j["rows"] = Json::array();
    for (const Row& r : rows)
      j["rows"].push_back({{"dx", r.dx}, {"particles", std::llround(r.particles)}, {"locate_s", r.locate},
                           {"floaters25_s", r.floaters}, {"random25_s", r.random}, {"floaters25_ref_s", r.floatersRef},
                           {"random25_ref_s", r.randomRef}, {"ref_ratio", ratio(r.floatersRef, r.floaters)},
                           {"ref_ratio_random", ratio(r.randomRef, r.random)}, {"peak_mb", r.peak}});
    std::printf("%s\n", jsonText(j).c_str());
    return;
  }
  std::printf("volume %s, iso %s, median of %d runs, %d threads, OpenCL device %s\n", file.c_str(), a.iso.c_str(),
              a.runs, ctx.threads, dev->description().c_str());
  std::printf("%8s %10s %9s %13s %9s %12s %9s %9s\n", "dx", "particles", "locate_s", "floaters25_s", "(ref x)",
              "random25_s", "(ref x)", "peak_mb");
  for (const Row& r : rows)
    std::printf("%8g %10.0f %9.3f %13.3f %8.2fx %12.3f %8.2fx %9.0f\n", r.dx, r.particles, r.locate, r.floaters,
                ratio(r.floatersRef, r.floaters), r.random, ratio(r.randomRef, r.random), r.peak);
  std::printf("(ref x = C++ reference time / OpenCL time, measured in the same run; peak_mb = peak resident memory so far)\n");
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
  for (CLI::App* sub : bench->get_subcommands({})) addLimitOptions(sub);
}

}  // namespace vf::cli
