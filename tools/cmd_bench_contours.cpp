// bench contours: the contour rows of the thesis's Table 6.2 on a 256³ scan,
// per Δx — one view of SilhouetteFollow as it draws by default (traced on
// the volume, `contour_curvature_s`), the same with method = "flies"
// (curvature along each fly's trace, `contour_flies_s`, its blur cached),
// and SilhouetteIsodepth
// (`contour_isodepth_s`), both at threshold 0.4 with 10 segments of 0.005,
// traced and drawn for the flies the view sees. The view and sets are bench
// visibility's; the visibility stage is not in the times. Then the link
// hatching experiment on the same set: LinkHatches along the superior
// direction (`links_s`) and 25 DistributeLinks steps (`distribute_links25_s`,
// C++). A command, not a test.
#include <cmath>
#include <cstdio>
#include <memory>

#include "bench_support.h"
#include "scene/scene.h"
#include "view/visibility.h"
#include "styles/visualiser.h"
#include "volume/blurred_volume.h"

namespace vf::cli {

namespace {

struct Row {
  double dx = 0;
  size_t particles = 0, visible = 0, curvatureMarks = 0, fliesMarks = 0, isodepthMarks = 0;
  double curvature = 0, flies = 0, isodepth = 0, links = 0, distribute = 0, peak = 0;
  // SilhouetteFollow's strokes: how many, their median length in PNG pixels
  // (200 dpi), the pixels inked, and overdraw = ink laid (length x width)
  // over them.
  size_t paths = 0, inkedPx = 0;
  double medianPathPx = 0, overdraw = 0;
};

// The SilhouetteFollow strokes' figures, rasterised at the page's PNG
// resolution: a pixel is inked when a sample along a stroke (every quarter
// pixel, across its width) falls in it.
void strokeFigures(Session& session, const Visualiser& vis, const Swarm& s, const View& view, const Volume& vol,
                   const ViewVisibility& seen, Row& r) {
  const MarkList marks = swarmMarks(session, vis, s, view, vol, seen);
  const double px = view.page.dpi / 72.0;
  const int w = int(std::ceil(view.page.width * px)), h = int(std::ceil(view.page.height * px));
  std::vector<uint8_t> inked(size_t(w) * size_t(h), 0);
  std::vector<double> lengths;
  double laid = 0;
  for (const Mark& m : marks.marks) {
    if (m.kind != Mark::Kind::Stroke) continue;
    double len = 0;
    const double half = 0.5 * m.size * px;
    for (uint32_t k = 0; k + 1 < m.count; ++k) {
      const PagePoint& a = marks.point(m, k);
      const PagePoint& b = marks.point(m, k + 1);
      const double ax = a[0] * px, ay = a[1] * px, bx = b[0] * px, by = b[1] * px;
      const double l = std::hypot(bx - ax, by - ay);
      len += l;
      const double nx = l > 0 ? -(by - ay) / l : 0, ny = l > 0 ? (bx - ax) / l : 0;
      const int along = std::max(1, int(std::ceil(l * 4))), across = std::max(1, int(std::ceil(2 * half * 4)));
      for (int i = 0; i <= along; ++i)
        for (int j = 0; j <= across; ++j) {
          const double t = double(i) / along, u = (double(j) / across - 0.5) * 2 * half;
          const int x = int(ax + (bx - ax) * t + nx * u), y = int(ay + (by - ay) * t + ny * u);
          if (x >= 0 && y >= 0 && x < w && y < h) inked[size_t(y) * size_t(w) + size_t(x)] = 1;
        }
    }
    lengths.push_back(len);
    laid += len * std::max(1.0, 2 * half);
  }
  size_t area = 0;
  for (uint8_t v : inked) area += v;
  r.paths = lengths.size();
  r.inkedPx = area;
  r.medianPathPx = lengths.empty() ? 0 : median(lengths);
  r.overdraw = area ? laid / double(area) : 0;
}

struct ContourBenchArgs : BenchOptions {
  bool unchained = false;  // the pieces as traced (chain = false, snap = false)
};

// The two contour visualisers and the view they draw in.
struct Contours {
  View view;
  std::unique_ptr<Visualiser> follow, flies, isodepth;
};

Contours makeContours(const Volume& vol, bool unchained) {
  const OutputSpec output;
  toml::table settings{{"threshold", 0.4}, {"segments", 10}, {"length", 0.005}, {"chain", !unchained}};
  toml::table follow = settings;
  follow.insert_or_assign("snap", !unchained);
  toml::table flies = follow;
  flies.insert_or_assign("method", "flies");
  // --unchained measures the per-fly pieces as traced, whichever method.
  if (unchained) follow = flies;
  Params pf(&follow, "bench", "SilhouetteFollow"), pff(&flies, "bench", "SilhouetteFollow"),
      pi(&settings, "bench", "SilhouetteIsodepth");
  return {benchView(output.page(), vol), makeVisualiser("SilhouetteFollow", pf), makeVisualiser("SilhouetteFollow", pff),
          makeVisualiser("SilhouetteIsodepth", pi)};
}

// The link hatching experiment on the same set: LinkHatches along the
// superior direction, then 25 DistributeLinks steps, from a fresh copy each run.
void timeLinks(const ContourBenchArgs& a, BenchSetup& b, const Swarm& s, Row& r) {
  std::vector<double> tl, td;
  for (int run = 0; run < a.runs; ++run) {
    Swarm linked = s;
    tl.push_back(runBehaviour("LinkHatches", toml::table{{"direction", toml::array{0, 0, 1}}}, linked, b.vol, b.ctx));
    td.push_back(runBehaviour("DistributeLinks", toml::table{{"steps", 25}}, linked, b.vol, b.ctx));
  }
  r.links = median(tl);
  r.distribute = median(td);
}

Row measureRow(const ContourBenchArgs& a, double dx, BenchSetup& b, const Contours& c) {
  Row r;
  r.dx = dx;
  const Swarm s = benchSet(a, dx, b, "bench");
  r.particles = s.size();
  const ViewVisibility seen = benchVisibility(b, c.view, s, r.visible, true);
  r.curvature = timeSwarmMarks(a.runs, b.session, *c.follow, s, c.view, b.vol, seen, r.curvatureMarks);
  r.flies = timeSwarmMarks(a.runs, b.session, *c.flies, s, c.view, b.vol, seen, r.fliesMarks);
  strokeFigures(b.session, *c.follow, s, c.view, b.vol, seen, r);
  r.isodepth = timeSwarmMarks(a.runs, b.session, *c.isodepth, s, c.view, b.vol, seen, r.isodepthMarks);
  timeLinks(a, b, s, r);
  r.peak = peakMb();
  return r;
}

void runContourBench(const ContourBenchArgs& a, const Common& common) {
  BenchSetup b(a, common);
  const Contours contours = makeContours(b.vol, a.unchained);
  blurredVolume(b.session, b.vol, 1.5, b.ctx.threads);  // a per-volume cost, cached: bench hatching times it
  std::vector<Row> rows;
  for (double dx : a.dx) {
    b.progress.begin("dx " + std::to_string(dx));
    rows.push_back(measureRow(a, dx, b, contours));
    b.progress.end(std::to_string(rows.back().particles) + " flies, " + std::to_string(rows.back().visible) + " seen");
  }
  if (a.json) {
    printBenchJson(benchJson(a, b.file, b.ctx.threads), rows, [](const Row& r) {
      return Json{{"dx", r.dx}, {"particles", r.particles}, {"visible", r.visible},
                  {"contour_curvature_s", r.curvature}, {"contour_flies_s", r.flies}, {"contour_isodepth_s", r.isodepth},
                  {"curvature_marks", r.curvatureMarks}, {"flies_marks", r.fliesMarks}, {"isodepth_marks", r.isodepthMarks},
                  {"paths", r.paths}, {"median_path_px", r.medianPathPx}, {"inked_px", r.inkedPx},
                  {"overdraw", r.overdraw},
                  {"links_s", r.links}, {"distribute_links25_s", r.distribute}, {"peak_mb", r.peak}};
    });
    return;
  }
  printBenchTable(
      formatted("volume %s, iso %s, one view (azimuth 180, elevation 20), threshold 0.4, 10 segments of 0.005, "
                "median of %d runs, %d threads",
                b.file.c_str(), a.iso.c_str(), a.runs, b.ctx.threads),
      {{8, "dx"}, {10, "particles"}, {9, "visible"}, {20, "contour_curvature_s"}, {16, "contour_flies_s"},
       {19, "contour_isodepth_s"}, {7, "paths"}, {15, "median_path_px"}, {9, "inked_px"}, {9, "overdraw"}, {8, "links_s"},
       {21, "distribute_links25_s"}, {8, "peak_mb"}},
      rows, [](const Row& r) {
        std::printf("%8g %10zu %9zu %20.3f %16.3f %19.3f %7zu %15.1f %9zu %9.2f %8.3f %21.3f %8.0f\n", r.dx, r.particles,
                    r.visible, r.curvature, r.flies, r.isodepth, r.paths, r.medianPathPx, r.inkedPx, r.overdraw, r.links,
                    r.distribute, r.peak);
      });
}

}  // namespace

void addContourBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<ContourBenchArgs>();
  auto* c = bench->add_subcommand("contours", "SilhouetteFollow and SilhouetteIsodepth contours per Δx (Table 6.2)");
  addBenchOptions(c, *a, "contours");
  c->add_flag("--unchained", a->unchained, "draw the contour pieces as traced (chain = false, snap = false): the figures before chaining");
  c->callback([a, &common] { runContourBench(*a, common); });
}

}  // namespace vf::cli
