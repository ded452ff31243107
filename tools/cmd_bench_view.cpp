// bench view (issue 23 §1): what one view costs once the behaviours have
// run — the stages a user tunes: visibility (cone splatting at the ID
// buffer a 150 mm page at 200 dpi gets, with the near-field walk), the
// visualiser (the demo skull's StippleScaled, composed) and the SVG, each the
// median of several runs, their per-run total and the frame rate it gives.
// Per Table 6.1 step; `--iso 30 --dx 0.0025` is the 1.36M set. A command,
// not a test.
#include <cstdio>

#include "bench_stipples.h"
#include "bench_support.h"

namespace vf::cli {

namespace {

struct Row {
  double dx = 0;
  size_t particles = 0, dots = 0;
  int buffer = 0;
  double first = 0, visibility = 0, prepare = 0, splat = 0, nearField = 0, visualise = 0, svg = 0, total = 0, fps = 0;
};

Row measureRow(const ViewBenchOptions& a, double dx, BenchSetup& b, const StippleBench& sb) {
  Row r;
  r.dx = dx;
  const Swarm s = benchSet(a, dx, b);
  r.particles = s.size();
  std::vector<double> tVis, tPrep, tSplat, tNear, tDraw, tSvg, tTotal;
  for (int run = 0; run < a.runs; ++run) {
    // Each run turns the camera on by `orbit` degrees: what a drag or a
    // turntable asks for, so nothing found for one view answers the next.
    const View view = benchView(sb.page, b.vol, a.orbit * run);
    auto t0 = Clock::now();
    const ViewVisibility seen = seeStipples(s, a.resolution, b, view);
    tVis.push_back(secondsSince(t0));
    tPrep.push_back(seen.prepareSeconds);
    tSplat.push_back(seen.splatSeconds);
    tNear.push_back(seen.nearSeconds);
    auto t1 = Clock::now();
    const Drawing d = drawStipples(b.session, *sb.vis, s, sb.style, view, b.vol, seen);
    tDraw.push_back(secondsSince(t1));
    auto t2 = Clock::now();
    writeSvg(d, sb.svgFile);
    tSvg.push_back(secondsSince(t2));
    tTotal.push_back(secondsSince(t0));
    r.buffer = seen.width;
    r.dots = d.dotCount();
  }
  // The first view finds what later views reuse (spacing, facing normals,
  // surface points, the buffer's memory): a single render's cost.
  r.first = tTotal.front();
  r.visibility = median(tVis);
  r.prepare = median(tPrep);
  r.splat = median(tSplat);
  r.nearField = median(tNear);
  r.visualise = median(tDraw);
  r.svg = median(tSvg);
  r.total = median(tTotal);
  r.fps = r.total > 0 ? 1.0 / r.total : 0.0;
  return r;
}

void runViewBench(const ViewBenchOptions& a, const Common& common) {
  BenchSetup b(a, common);
  const StippleBench sb(b.vol);
  std::vector<Row> rows;
  for (double dx : a.dx) {
    b.progress.begin("dx " + std::to_string(dx));
    rows.push_back(measureRow(a, dx, b, sb));
    b.progress.end(std::to_string(rows.back().particles) + " flies");
  }
  if (a.json) {
    Json j = benchJson(a, b.file, b.ctx.threads);
    j["resolution"] = a.resolution;
    j["orbit_deg"] = a.orbit;
    printBenchJson(j, rows, [](const Row& r) {
      return Json{{"dx", r.dx}, {"particles", r.particles}, {"dots", r.dots}, {"buffer", r.buffer},
                  {"visibility_s", r.visibility}, {"prepare_s", r.prepare}, {"splat_s", r.splat},
                  {"near_field_s", r.nearField}, {"visualise_s", r.visualise}, {"svg_s", r.svg},
                  {"total_s", r.total}, {"fps", r.fps}, {"first_total_s", r.first}};
    });
    return;
  }
  printBenchTable(
      formatted("volume %s, iso %s, views from azimuth 180 on by %g degrees per run, elevation 20, of a 150 mm page at 200 dpi, "
                "StippleScaled, median of %d runs, %d threads",
                b.file.c_str(), a.iso.c_str(), a.orbit, a.runs, b.ctx.threads),
      {{8, "dx"}, {10, "particles"}, {9, "dots"}, {7, "buffer"}, {13, "visibility_s"}, {10, "prepare_s"}, {8, "splat_s"},
       {13, "near_field_s"}, {12, "visualise_s"},
       {8, "svg_s"}, {8, "total_s"}, {6, "fps"}, {8, "first_s"}},
      rows,
      [](const Row& r) {
        std::printf("%8g %10zu %9zu %7d %13.3f %10.3f %8.3f %13.3f %12.3f %8.3f %8.3f %6.2f %8.3f\n", r.dx,
                    r.particles, r.dots, r.buffer, r.visibility, r.prepare, r.splat, r.nearField, r.visualise, r.svg,
                    r.total, r.fps, r.first);
      },
      "(visibility_s: the whole visibility stage at that ID buffer side, of it prepare_s the spacing and facing normals, "
      "splat_s the cones and near_field_s the walk to the eye; visualise_s: StippleScaled's marks composed "
      "into the drawing; svg_s: writing it; total_s: the three in one run, median over the runs, of a session that already showed "
      "the flies once; first_s: the first run's total, which finds what later views reuse)");
}

}  // namespace

void addViewBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<ViewBenchOptions>();
  auto* c = bench->add_subcommand("view", "one view's per-view stages per Δx: visibility, visualiser, SVG, frames/s");
  addBenchOptions(c, *a, "the view");
  c->add_option("--resolution", a->resolution, "ID buffer side in pixels (0 = what the page's PNG gets, up to 4096)")
      ->check(CLI::Range(0, 16384));
  c->add_option("--orbit", a->orbit, "azimuth degrees between one run's view and the next (0 = the same view every run)")
      ->check(CLI::Range(0.0, 360.0))
      ->capture_default_str();
  c->callback([a, &common] { runViewBench(*a, common); });
}

}  // namespace vf::cli
