// bench visibility: the cone-splatting row of the thesis's Table 6.2 and its
// ground truth. For each Δx of the Table 6.1 sets on a 256³ scan: particles,
// one view's cone splatting into a 1024×1024 ID buffer (`splat_s`, median of
// several runs), the Embree truth (`embree_s` = mesh + BVH + one ray per
// front-facing fly) and the peak memory. A command, not a test.
#include <cstdio>
#include <memory>

#include "bench_support.h"
#include "core/parallel.h"
#include "json_output.h"
#include "visibility/agreement.h"
#include "visibility/ray_truth.h"
#include "visibility/visibility.h"
#include "volume/loaders/loaders.h"

namespace vf::cli {

namespace {

struct VisibilityBenchArgs : BenchOptions {
  int resolution = 1024;
};

struct Row {
  double dx = 0;
  size_t particles = 0, frontFacing = 0;
  double splat = 0, spacing = 0, near = 0, mesh = 0, bvh = 0, rays = 0, embree = 0, f1 = 0, peak = 0;
};

void runVisibilityBench(const VisibilityBenchArgs& a, const Common& common) {
  Progress progress(common.quiet);
  std::string file;
  const Volume vol = loadBenchVolume(a.volume, progress, file);
  RunContext ctx{vol};
  ctx.threads = resolveThreads(a.threads);
  // A square page, so the 1024-pixel side is the whole buffer.
  Page page;
  page.width = page.height = 425.2;
  const View view = benchView(page, vol);
  BufferSettings buffer;
  buffer.resolution = a.resolution;
  FilterSettings filter;
  filter.enabled = true;
  std::vector<Row> rows;
  for (double dx : a.dx) {
    progress.begin("dx " + std::to_string(dx));
    Row r;
    r.dx = dx;
    Swarm s;
    runBehaviour("InitIsoBruteforce", toml::table{{"iso", a.iso}, {"step", dx}}, s, vol, ctx);
    if (a.floaters > 0) runBehaviour("DistributeFloaters", toml::table{{"steps", a.floaters}}, s, vol, ctx);
    r.particles = s.size();
    std::vector<double> times, nearTimes;
    ViewVisibility seen;
    for (int run = 0; run < a.runs; ++run) {
      seen = computeVisibility({&s}, {filter}, view, buffer, ctx.threads, &vol);
      times.push_back(seen.seconds);
      nearTimes.push_back(seen.nearSeconds);
    }
    r.splat = median(times);
    r.near = median(nearTimes);
    std::vector<double> spacingTimes;
    for (int run = 0; run < a.runs; ++run) {
      const auto t0 = Clock::now();
      particleSpacing(s, ctx.threads);
      spacingTimes.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    }
    r.spacing = median(spacingTimes);
    const auto start = Clock::now();
    IsoSurfaceTruth truth(vol, {s.isoNormalised}, ctx.threads);
    const auto raysStart = Clock::now();
    const auto candidates = truthCandidates(seen.labels[0]);
    const auto visible = truth.visible(s.position, candidates, view.camera, defaultTruthTolerance(vol), ctx.threads);
    r.rays = std::chrono::duration<double>(Clock::now() - raysStart).count();
    r.embree = std::chrono::duration<double>(Clock::now() - start).count();
    r.mesh = truth.meshSeconds();
    r.bvh = truth.bvhSeconds();
    const Agreement ag = compareVisibility(seen.labels[0], visible);
    r.frontFacing = ag.frontFacing;
    r.f1 = ag.f1();
    r.peak = peakMb();
    rows.push_back(r);
    progress.end(std::to_string(r.particles) + " flies");
  }
  if (a.json) {
    Json j = benchJson(a, file, ctx.threads);
    j["buffer"] = a.resolution;
    j["rows"] = Json::array();
    for (const Row& r : rows)
      j["rows"].push_back({{"dx", r.dx}, {"particles", r.particles}, {"front_facing", r.frontFacing},
                           {"splat_s", r.splat}, {"spacing_s", r.spacing}, {"near_s", r.near}, {"embree_s", r.embree}, {"mesh_s", r.mesh},
                           {"bvh_s", r.bvh}, {"rays_s", r.rays}, {"f1", r.f1}, {"peak_mb", r.peak}});
    std::printf("%s\n", jsonText(j).c_str());
    return;
  }
  std::printf("volume %s, iso %s, one view (azimuth 180, elevation 20) at %dx%d, splat median of %d runs, %d threads\n", file.c_str(),
              a.iso.c_str(), a.resolution, a.resolution, a.runs, ctx.threads);
  std::printf("%8s %10s %12s %9s %10s %8s %9s %8s %8s %8s %7s %8s\n", "dx", "particles", "front_facing", "splat_s",
              "spacing_s", "near_s", "embree_s", "mesh_s", "bvh_s", "rays_s", "f1", "peak_mb");
  for (const Row& r : rows)
    std::printf("%8g %10zu %12zu %9.3f %10.3f %8.3f %9.3f %8.3f %8.3f %8.3f %7.4f %8.0f\n", r.dx, r.particles,
                r.frontFacing, r.splat, r.spacing, r.near, r.embree, r.mesh, r.bvh, r.rays, r.f1, r.peak);
  std::printf("(splat_s: the whole visibility stage, spacing estimate and near-field check included (spacing_s, "
              "near_s alone); embree_s = mesh + BVH "
              "+ rays (16-voxel trilinear near field, then Embree); f1 against that truth at this fixed buffer; "
              "peak_mb = peak resident memory so far)\n");
}

}  // namespace

void addVisibilityBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<VisibilityBenchArgs>();
  auto* c = bench->add_subcommand("visibility", "thesis Table 6.2 cone-splatting row, with the Embree truth per Δx");
  addBenchOptions(c, *a, "splatting", "worker threads (0 = all cores)", "splatting runs per figure; the median is reported");
  c->add_option("--resolution", a->resolution, "ID buffer side in pixels")->check(CLI::Range(16, 16384))->capture_default_str();
  c->callback([a, &common] { runVisibilityBench(*a, common); });
}

}  // namespace vf::cli
