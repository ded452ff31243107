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
#include "core/parallel.h"
#include "json_output.h"
#include "scene/scene.h"
#include "visibility/visibility.h"
#include "visualisers/visualiser.h"
#include "volume/blurred_volume.h"

namespace vf::cli {

namespace {

struct ContourBenchArgs : BenchOptions {};

struct Row {
  double dx = 0;
  size_t particles = 0, visible = 0, curvatureMarks = 0, isodepthMarks = 0;
  double curvature = 0, isodepth = 0, links = 0, distribute = 0, peak = 0;
};

void runContourBench(const ContourBenchArgs& a, const Common& common) {
  Progress progress(common.quiet);
  std::string file;
  const Volume vol = loadBenchVolume(a.volume, progress, file);
  RunContext ctx{vol};
  ctx.threads = resolveThreads(a.threads);
  const OutputSpec output;
  const View view = benchView(output.page(), vol);
  FilterSettings filter;
  filter.enabled = true;
  toml::table settings{{"threshold", 0.4}, {"segments", 10}, {"length", 0.005}};
  Params pf(&settings, "bench", "SilhouetteFollow"), pi(&settings, "bench", "SilhouetteIsodepth");
  const auto follow = makeVisualiser("SilhouetteFollow", pf), isodepth = makeVisualiser("SilhouetteIsodepth", pi);
  blurredVolume(vol, 1.5, ctx.threads);  // the blur is a per-volume cost, cached (bench hatching times it)

  std::vector<Row> rows;
  for (double dx : a.dx) {
    progress.begin("dx " + std::to_string(dx));
    Row r;
    r.dx = dx;
    Swarm s;
    s.name = "bench";
    runBehaviour("InitIsoBruteforce", toml::table{{"iso", a.iso}, {"step", dx}}, s, vol, ctx);
    if (a.floaters > 0) runBehaviour("DistributeFloaters", toml::table{{"steps", a.floaters}}, s, vol, ctx);
    r.particles = s.size();
    const ViewVisibility seen = computeVisibility({&s}, {filter}, view, BufferSettings{}, ctx.threads, &vol);
    for (uint8_t l : seen.labels[0]) r.visible += l == 1;
    std::vector<double> tc, ti;
    for (int run = 0; run < a.runs; ++run) {
      auto t0 = Clock::now();
      r.curvatureMarks = drawSwarmMarks(*follow, s, view, vol, seen);
      tc.push_back(secondsSince(t0));
      t0 = Clock::now();
      r.isodepthMarks = drawSwarmMarks(*isodepth, s, view, vol, seen);
      ti.push_back(secondsSince(t0));
    }
    r.curvature = median(tc);
    r.isodepth = median(ti);
    std::vector<double> tl, td;
    for (int run = 0; run < a.runs; ++run) {
      Swarm linked = s;
      tl.push_back(runBehaviour("LinkHatches", toml::table{{"direction", toml::array{0, 0, 1}}}, linked, vol, ctx));
      td.push_back(runBehaviour("DistributeLinks", toml::table{{"steps", 25}}, linked, vol, ctx));
    }
    r.links = median(tl);
    r.distribute = median(td);
    r.peak = peakMb();
    rows.push_back(r);
    progress.end(std::to_string(r.particles) + " flies, " + std::to_string(r.visible) + " seen");
  }
  if (a.json) {
    Json j = benchJson(a, file, ctx.threads);
    j["rows"] = Json::array();
    for (const Row& r : rows)
      j["rows"].push_back({{"dx", r.dx}, {"particles", r.particles}, {"visible", r.visible},
                           {"contour_curvature_s", r.curvature}, {"contour_isodepth_s", r.isodepth},
                           {"curvature_marks", r.curvatureMarks}, {"isodepth_marks", r.isodepthMarks},
                           {"links_s", r.links}, {"distribute_links25_s", r.distribute}, {"peak_mb", r.peak}});
    std::printf("%s\n", jsonText(j).c_str());
    return;
  }
  std::printf("volume %s, iso %s, one view (azimuth 180, elevation 20), threshold 0.4, 10 segments of 0.005, median of "
              "%d runs, %d threads\n",
              file.c_str(), a.iso.c_str(), a.runs, ctx.threads);
  std::printf("%8s %10s %9s %20s %19s %8s %21s %8s\n", "dx", "particles", "visible", "contour_curvature_s",
              "contour_isodepth_s", "links_s", "distribute_links25_s", "peak_mb");
  for (const Row& r : rows)
    std::printf("%8g %10zu %9zu %20.3f %19.3f %8.3f %21.3f %8.0f\n", r.dx, r.particles, r.visible, r.curvature,
                r.isodepth, r.links, r.distribute, r.peak);
}

}  // namespace

void addContourBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<ContourBenchArgs>();
  auto* c = bench->add_subcommand("contours", "SilhouetteFollow and SilhouetteIsodepth contours per Δx (Table 6.2)");
  addBenchOptions(c, *a, "contours");
  c->callback([a, &common] { runContourBench(*a, common); });
}

}  // namespace vf::cli
