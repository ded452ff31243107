// bench hatching: the hatching rows of the thesis's Tables 6.1 and 6.2 on a
// 256³ scan, per Δx: the Gaussian blur (`blur_s`, cache cleared first),
// curvature for every fly (`curvature_s`, blur cached), 25 SmoothField steps
// on OpenCL (`smooth25_s`) and their threaded C++ reference in the same run
// (`smooth_ref_ratio` = reference / OpenCL), and one view of hatches with
// Table 6.2's settings — 10 segments of length 0.005 — traced and drawn:
// `trace1_s` a single preferred direction, `trace2_s` the smoothed field
// with cross-hatching. The view and sets are bench visibility's; the
// visibility stage is not in the tracing times. A command, not a test.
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
  size_t particles = 0, visible = 0, strokes1 = 0, strokes2 = 0;
  double blur = 0, curvature = 0, smooth = 0, smoothRef = 0, ratio = 0, trace1 = 0, trace2 = 0, peak = 0;
};

struct HatchBenchArgs : BenchOptions {
  double scale = 1.5;
};

// The two hatch visualisers (Table 6.2's settings) and the view they draw in.
struct Hatchers {
  View view;
  std::unique_ptr<Visualiser> single, cross;
};

Hatchers makeHatchers(const Volume& vol) {
  const OutputSpec output;
  toml::table one{{"direction", toml::array{0, 0, 1}}, {"segments", 10}, {"length", 0.005}};
  toml::table two{{"direction", "field"}, {"cross", true}, {"segments", 10}, {"length", 0.005}};
  Params p1(&one, "bench", "Hatch"), p2(&two, "bench", "Hatch");
  return {benchView(output.page(), vol), makeVisualiser("Hatch", p1), makeVisualiser("Hatch", p2)};
}

// The field's cost: the blur (its cache cleared, so every run pays it) and
// curvature, then 25 SmoothField steps on both paths from the same curved
// set; `s` ends smoothed on OpenCL, what the tracing draws.
void timeField(const HatchBenchArgs& a, BenchSetup& b, Swarm& s, Row& r) {
  std::vector<double> tBlur, tCurv, tSmooth, tRef;
  for (int run = 0; run < a.runs; ++run) {
    clearBlurCache(b.session);
    const auto t0 = Clock::now();
    blurredVolume(b.session, b.vol, a.scale, b.ctx.threads);
    tBlur.push_back(secondsSince(t0));
    tCurv.push_back(runBehaviour("Curvature", toml::table{{"scale", a.scale}}, s, b.vol, b.ctx));
  }
  const Swarm curved = s;
  for (int run = 0; run < a.runs; ++run) {
    Swarm ref = curved;
    tRef.push_back(runBehaviour("SmoothField", toml::table{{"steps", 25}, {"backend", "reference"}}, ref, b.vol, b.ctx));
    s = curved;
    tSmooth.push_back(runBehaviour("SmoothField", toml::table{{"steps", 25}, {"backend", "opencl"}}, s, b.vol, b.ctx));
  }
  r.blur = median(tBlur);
  r.curvature = median(tCurv);
  r.smooth = median(tSmooth);
  r.smoothRef = median(tRef);
  r.ratio = r.smooth > 0 ? r.smoothRef / r.smooth : 0.0;
}

// Both kinds of hatches traced and drawn for the flies the view sees.
void timeTracing(const HatchBenchArgs& a, BenchSetup& b, const Hatchers& h, const Swarm& s, Row& r) {
  const ViewVisibility seen = benchVisibility(b, h.view, s, r.visible);
  r.trace1 = timeSwarmMarks(a.runs, b.session, *h.single, s, h.view, b.vol, seen, r.strokes1);
  r.trace2 = timeSwarmMarks(a.runs, b.session, *h.cross, s, h.view, b.vol, seen, r.strokes2);
}

void printReport(const HatchBenchArgs& a, const BenchSetup& b, const std::vector<Row>& rows) {
  if (a.json) {
    Json j = benchJson(a, b.file, b.ctx.threads);
    j["scale"] = a.scale;
    printBenchJson(j, rows, [](const Row& r) {
      return Json{{"dx", r.dx}, {"particles", r.particles}, {"visible", r.visible}, {"blur_s", r.blur},
                  {"curvature_s", r.curvature}, {"smooth25_s", r.smooth}, {"smooth25_ref_s", r.smoothRef},
                  {"smooth_ref_ratio", r.ratio}, {"trace1_s", r.trace1}, {"trace2_s", r.trace2},
                  {"strokes1", r.strokes1}, {"strokes2", r.strokes2}, {"peak_mb", r.peak}};
    });
    return;
  }
  printBenchTable(
      formatted("volume %s, iso %s, blur %g voxels, one view (azimuth 180, elevation 20), median of %d runs, %d threads",
                b.file.c_str(), a.iso.c_str(), a.scale, a.runs, b.ctx.threads),
      {{8, "dx"}, {10, "particles"}, {9, "visible"}, {7, "blur_s"}, {12, "curvature_s"}, {11, "smooth25_s"},
       {9, "ref_s"}, {7, "ratio"}, {9, "trace1_s"}, {9, "trace2_s"}, {8, "peak_mb"}},
      rows,
      [](const Row& r) {
        std::printf("%8g %10zu %9zu %7.3f %12.3f %11.3f %9.3f %7.2f %9.3f %9.3f %8.0f\n", r.dx, r.particles,
                    r.visible, r.blur, r.curvature, r.smooth, r.smoothRef, r.ratio, r.trace1, r.trace2, r.peak);
      },
      "(smooth25_s: 25 SmoothField steps on OpenCL, ref_s on the threaded C++ reference, ratio = ref/OpenCL; "
      "trace1_s: single-direction hatches, trace2_s: field cross-hatches, 10 segments of 0.005, traced and "
      "drawn for the flies this view sees)");
}

void runHatchBench(const HatchBenchArgs& a, const Common& common) {
  BenchSetup b(a, common);
  const Hatchers hatchers = makeHatchers(b.vol);
  std::vector<Row> rows;
  for (double dx : a.dx) {
    b.progress.begin("dx " + std::to_string(dx));
    Row r;
    r.dx = dx;
    Swarm s = benchSet(a, dx, b, "bench");
    r.particles = s.size();
    timeField(a, b, s, r);
    timeTracing(a, b, hatchers, s, r);
    r.peak = peakMb();
    rows.push_back(r);
    b.progress.end(std::to_string(r.particles) + " flies, " + std::to_string(r.visible) + " seen");
  }
  printReport(a, b, rows);
}

}  // namespace

void addHatchingBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<HatchBenchArgs>();
  auto* c = bench->add_subcommand("hatching", "blur, curvature, 25 SmoothField steps (OpenCL vs reference), hatch tracing per Δx");
  addBenchOptions(c, *a, "hatching");
  c->add_option("--scale", a->scale, "curvature blur σ in voxels")->check(CLI::Range(0.0, 16.0))->capture_default_str();
  c->callback([a, &common] { runHatchBench(*a, common); });
}

}  // namespace vf::cli
