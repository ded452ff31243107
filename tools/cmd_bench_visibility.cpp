// bench visibility: the cone-splatting row of the thesis's Table 6.2 and its
// ground truth. For each Δx of the Table 6.1 sets on a 256³ scan: particles,
// one view's cone splatting into a 1024×1024 ID buffer (`splat_s`, median of
// several runs), the Embree truth (`embree_s` = mesh + BVH + one ray per
// front-facing fly, with its parts, the mesh's triangles and the rays' rate:
// what the truth costs on a real scan, e.g. --volume LIDC2.mha --iso 180)
// and the peak memory. A command, not a test.
#include <algorithm>
#include <cstdio>
#include <memory>

#include "bench_support.h"
#include "view/agreement.h"
#include "view/ray_truth.h"
#include "view/visibility.h"

namespace vf::cli {

namespace {

struct Row {
  double dx = 0;
  size_t particles = 0, frontFacing = 0, triangles = 0, truthRays = 0;
  double splat = 0, spacing = 0, near = 0, mesh = 0, bvh = 0, rays = 0, embree = 0, f1 = 0, peak = 0;
  double mraysPerSecond = 0;
};

struct VisibilityBenchArgs : BenchOptions {
  int resolution = 1024;
};

// The visibility stage (its near-field share from its own clock) and the
// spacing estimate alone, each the median of the runs; the last run's labels.
ViewVisibility timeSplatting(const VisibilityBenchArgs& a, BenchSetup& b, const View& view, const Swarm& s, Row& r) {
  BufferSettings buffer;
  buffer.resolution = a.resolution;
  FilterSettings filter;
  filter.enabled = true;
  // Table 6.2's row times the cones, which the default walk would not draw.
  filter.cones = FilterSettings::Cones::Always;
  std::vector<double> times, nearTimes, spacingTimes;
  ViewVisibility seen;
  for (int run = 0; run < a.runs; ++run) {
    seen = computeVisibility({&s}, {filter}, view, buffer, b.ctx.threads, {&b.vol, &b.session});
    times.push_back(seen.seconds);
    nearTimes.push_back(seen.nearSeconds);
  }
  for (int run = 0; run < a.runs; ++run) {
    const auto t0 = Clock::now();
    particleSpacing(s, b.ctx.threads);
    spacingTimes.push_back(secondsSince(t0));
  }
  r.splat = median(times);
  r.near = median(nearTimes);
  r.spacing = median(spacingTimes);
  return seen;
}

// The Embree truth for the flies the splatting drew, timed once: mesh, BVH
// and one ray a fly; and how far the splatting agrees with it.
void timeTruth(BenchSetup& b, const View& view, const Swarm& s, const ViewVisibility& seen, Row& r) {
  const auto start = Clock::now();
  IsoSurfaceTruth truth(b.session, b.vol, {s.isoNormalised}, b.ctx.threads);
  const auto raysStart = Clock::now();
  const auto candidates = truthCandidates(seen.labels[0]);
  const auto visible = truth.visible(s.position, candidates, view.camera, defaultTruthTolerance(b.vol), b.ctx.threads);
  r.rays = secondsSince(raysStart);
  r.embree = secondsSince(start);
  r.mesh = truth.meshSeconds();
  r.bvh = truth.bvhSeconds();
  r.triangles = truth.triangleCount();
  r.truthRays = size_t(std::count(candidates.begin(), candidates.end(), uint8_t(1)));
  r.mraysPerSecond = r.rays > 0 ? double(r.truthRays) / r.rays / 1e6 : 0.0;
  const Agreement ag = compareVisibility(seen.labels[0], visible);
  r.frontFacing = ag.frontFacing;
  r.f1 = ag.f1();
}

void printReport(const VisibilityBenchArgs& a, const BenchSetup& b, const std::vector<Row>& rows) {
  if (a.json) {
    Json j = benchJson(a, b.file, b.ctx.threads);
    j["buffer"] = a.resolution;
    printBenchJson(j, rows, [](const Row& r) {
      return Json{{"dx", r.dx}, {"particles", r.particles}, {"front_facing", r.frontFacing},
                  {"splat_s", r.splat}, {"spacing_s", r.spacing}, {"near_s", r.near}, {"embree_s", r.embree},
                  {"mesh_s", r.mesh}, {"bvh_s", r.bvh}, {"rays_s", r.rays}, {"f1", r.f1}, {"peak_mb", r.peak},
                  {"triangles", r.triangles}, {"truth_rays", r.truthRays}, {"mrays_per_s", r.mraysPerSecond}};
    });
    return;
  }
  printBenchTable(
      formatted("volume %s, iso %s, one view (azimuth 180, elevation 20) at %dx%d, splat median of %d runs, %d threads",
                b.file.c_str(), a.iso.c_str(), a.resolution, a.resolution, a.runs, b.ctx.threads),
      {{8, "dx"}, {10, "particles"}, {12, "front_facing"}, {9, "splat_s"}, {10, "spacing_s"}, {8, "near_s"},
       {9, "embree_s"}, {8, "mesh_s"}, {8, "bvh_s"}, {8, "rays_s"}, {7, "f1"}, {8, "peak_mb"}, {10, "triangles"},
       {10, "truth_rays"}, {11, "mrays_per_s"}},
      rows,
      [](const Row& r) {
        std::printf("%8g %10zu %12zu %9.3f %10.3f %8.3f %9.3f %8.3f %8.3f %8.3f %7.4f %8.0f %10zu %10zu %11.2f\n",
                    r.dx, r.particles, r.frontFacing, r.splat, r.spacing, r.near, r.embree, r.mesh, r.bvh, r.rays,
                    r.f1, r.peak, r.triangles, r.truthRays, r.mraysPerSecond);
      },
      "(splat_s: the whole visibility stage, spacing estimate and near-field check included (spacing_s, "
      "near_s alone); embree_s = mesh + BVH "
      "+ rays (16-voxel trilinear near field, then Embree); f1 against that truth at this fixed buffer; "
      "triangles: the truth's mesh; truth_rays: one a front-facing fly, mrays_per_s their rate; "
      "peak_mb = peak resident memory so far)");
}

void runVisibilityBench(const VisibilityBenchArgs& a, const Common& common) {
  BenchSetup b(a, common);
  // A square page, so the 1024-pixel side is the whole buffer.
  Page page;
  page.width = page.height = 425.2;
  const View view = benchView(page, b.vol);
  std::vector<Row> rows;
  for (double dx : a.dx) {
    b.progress.begin("dx " + std::to_string(dx));
    Row r;
    r.dx = dx;
    const Swarm s = benchSet(a, dx, b);
    r.particles = s.size();
    const ViewVisibility seen = timeSplatting(a, b, view, s, r);
    timeTruth(b, view, s, seen, r);
    r.peak = peakMb();
    rows.push_back(r);
    b.progress.end(std::to_string(r.particles) + " flies");
  }
  printReport(a, b, rows);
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
