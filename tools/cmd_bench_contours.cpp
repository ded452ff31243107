// bench contours: the contour rows of the thesis's Table 6.2 on a 256³ scan,
// per Δx — one view of SilhouetteFollow (curvature along the trace,
// `contour_curvature_s`, its blur cached) and SilhouetteIsodepth
// (`contour_isodepth_s`), both at threshold 0.4 with 10 segments of 0.005,
// traced and drawn for the flies the view sees. The view and sets are bench
// visibility's; the visibility stage is not in the times. Then the link
// hatching experiment on the same set: LinkHatches along the superior
// direction (`links_s`) and 25 DistributeLinks steps (`distribute_links25_s`,
// C++). A command, not a test.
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
  size_t particles = 0, visible = 0, curvatureMarks = 0, isodepthMarks = 0;
  double curvature = 0, isodepth = 0, links = 0, distribute = 0, peak = 0;
};

struct ContourBenchArgs : BenchOptions {};

// The two contour visualisers and the view they draw in.
struct Contours {
  View view;
  std::unique_ptr<Visualiser> follow, isodepth;
};

Contours makeContours(const Volume& vol) {
  const OutputSpec output;
  toml::table settings{{"threshold", 0.4}, {"segments", 10}, {"length", 0.005}};
  Params pf(&settings, "bench", "SilhouetteFollow"), pi(&settings, "bench", "SilhouetteIsodepth");
  return {benchView(output.page(), vol), makeVisualiser("SilhouetteFollow", pf),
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
  const ViewVisibility seen = benchVisibility(b, c.view, s, r.visible);
  r.curvature = timeSwarmMarks(a.runs, b.session, *c.follow, s, c.view, b.vol, seen, r.curvatureMarks);
  r.isodepth = timeSwarmMarks(a.runs, b.session, *c.isodepth, s, c.view, b.vol, seen, r.isodepthMarks);
  timeLinks(a, b, s, r);
  r.peak = peakMb();
  return r;
}

void runContourBench(const ContourBenchArgs& a, const Common& common) {
  BenchSetup b(a, common);
  const Contours contours = makeContours(b.vol);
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
                  {"contour_curvature_s", r.curvature}, {"contour_isodepth_s", r.isodepth},
                  {"curvature_marks", r.curvatureMarks}, {"isodepth_marks", r.isodepthMarks},
                  {"links_s", r.links}, {"distribute_links25_s", r.distribute}, {"peak_mb", r.peak}};
    });
    return;
  }
  printBenchTable(
      formatted("volume %s, iso %s, one view (azimuth 180, elevation 20), threshold 0.4, 10 segments of 0.005, "
                "median of %d runs, %d threads",
                b.file.c_str(), a.iso.c_str(), a.runs, b.ctx.threads),
      {{8, "dx"}, {10, "particles"}, {9, "visible"}, {20, "contour_curvature_s"}, {19, "contour_isodepth_s"},
       {8, "links_s"}, {21, "distribute_links25_s"}, {8, "peak_mb"}},
      rows, [](const Row& r) {
        std::printf("%8g %10zu %9zu %20.3f %19.3f %8.3f %21.3f %8.0f\n", r.dx, r.particles, r.visible, r.curvature,
                    r.isodepth, r.links, r.distribute, r.peak);
      });
}

}  // namespace

void addContourBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<ContourBenchArgs>();
  auto* c = bench->add_subcommand("contours", "SilhouetteFollow and SilhouetteIsodepth contours per Δx (Table 6.2)");
  addBenchOptions(c, *a, "contours");
  c->callback([a, &common] { runContourBench(*a, common); });
}

}  // namespace vf::cli
