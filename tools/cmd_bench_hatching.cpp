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
#include "core/parallel.h"
#include "drawing/compose.h"
#include "json_output.h"
#include "scene/scene.h"
#include "visibility/visibility.h"
#include "visualisers/visualiser.h"
#include "volume/blurred_volume.h"

namespace vf::cli {

namespace {

struct HatchBenchArgs : BenchOptions {
  double scale = 1.5;
};

struct Row {
  double dx = 0;
  size_t particles = 0, visible = 0, strokes1 = 0, strokes2 = 0;
  double blur = 0, curvature = 0, smooth = 0, smoothRef = 0, ratio = 0, trace1 = 0, trace2 = 0, peak = 0;
};

void runHatchBench(const HatchBenchArgs& a, const Common& common) {
  Progress progress(common.quiet);
  std::string file;
  const Volume vol = loadBenchVolume(a.volume, progress, file);
  RunContext ctx{vol};
  ctx.threads = resolveThreads(a.threads);
  const OutputSpec output;
  const View view = benchView(output.page(), vol);
  FilterSettings filter;
  filter.enabled = true;
  toml::table one{{"direction", toml::array{0, 0, 1}}, {"segments", 10}, {"length", 0.005}};
  toml::table two{{"direction", "field"}, {"cross", true}, {"segments", 10}, {"length", 0.005}};
  Params p1(&one, "bench", "Hatch"), p2(&two, "bench", "Hatch");
  const auto single = makeVisualiser("Hatch", p1), cross = makeVisualiser("Hatch", p2);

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
    std::vector<double> tBlur, tCurv, tSmooth, tRef, t1, t2;
    for (int run = 0; run < a.runs; ++run) {
      clearBlurCache();
      auto t0 = Clock::now();
      blurredVolume(vol, a.scale, ctx.threads);
      tBlur.push_back(secondsSince(t0));
      tCurv.push_back(runBehaviour("Curvature", toml::table{{"scale", a.scale}}, s, vol, ctx));
    }
    const Swarm curved = s;
    for (int run = 0; run < a.runs; ++run) {
      Swarm ref = curved;
      tRef.push_back(runBehaviour("SmoothField", toml::table{{"steps", 25}, {"backend", "reference"}}, ref, vol, ctx));
      s = curved;
      tSmooth.push_back(runBehaviour("SmoothField", toml::table{{"steps", 25}, {"backend", "opencl"}}, s, vol, ctx));
    }
    const ViewVisibility seen = computeVisibility({&s}, {filter}, view, BufferSettings{}, ctx.threads, &vol);
    for (uint8_t l : seen.labels[0]) r.visible += l == 1;
    for (int run = 0; run < a.runs; ++run) {
      auto t0 = Clock::now();
      r.strokes1 = drawSwarmMarks(*single, s, view, vol, seen);
      t1.push_back(secondsSince(t0));
      t0 = Clock::now();
      r.strokes2 = drawSwarmMarks(*cross, s, view, vol, seen);
      t2.push_back(secondsSince(t0));
    }
    r.blur = median(tBlur);
    r.curvature = median(tCurv);
    r.smooth = median(tSmooth);
    r.smoothRef = median(tRef);
    r.ratio = r.smooth > 0 ? r.smoothRef / r.smooth : 0.0;
    r.trace1 = median(t1);
    r.trace2 = median(t2);
    r.peak = peakMb();
    rows.push_back(r);
    progress.end(std::to_string(r.particles) + " flies, " + std::to_string(r.visible) + " seen");
  }
  if (a.json) {
    Json j = benchJson(a, file, ctx.threads);
    j["scale"] = a.scale;
    j["rows"] = Json::array();
    for (const Row& r : rows)
      j["rows"].push_back({{"dx", r.dx}, {"particles", r.particles}, {"visible", r.visible}, {"blur_s", r.blur},
                           {"curvature_s", r.curvature}, {"smooth25_s", r.smooth}, {"smooth25_ref_s", r.smoothRef},
                           {"smooth_ref_ratio", r.ratio}, {"trace1_s", r.trace1}, {"trace2_s", r.trace2},
                           {"strokes1", r.strokes1}, {"strokes2", r.strokes2}, {"peak_mb", r.peak}});
    std::printf("%s\n", jsonText(j).c_str());
    return;
  }
  std::printf("volume %s, iso %s, blur %g voxels, one view (azimuth 180, elevation 20), median of %d runs, %d threads\n",
              file.c_str(), a.iso.c_str(), a.scale, a.runs, ctx.threads);
  std::printf("%8s %10s %9s %7s %12s %11s %9s %7s %9s %9s %8s\n", "dx", "particles", "visible", "blur_s",
              "curvature_s", "smooth25_s", "ref_s", "ratio", "trace1_s", "trace2_s", "peak_mb");
  for (const Row& r : rows)
    std::printf("%8g %10zu %9zu %7.3f %12.3f %11.3f %9.3f %7.2f %9.3f %9.3f %8.0f\n", r.dx, r.particles, r.visible,
                r.blur, r.curvature, r.smooth, r.smoothRef, r.ratio, r.trace1, r.trace2, r.peak);
  std::printf("(smooth25_s: 25 SmoothField steps on OpenCL, ref_s on the threaded C++ reference, ratio = ref/OpenCL; "
              "trace1_s: single-direction hatches, trace2_s: field cross-hatches, 10 segments of 0.005, traced and "
              "drawn for the flies this view sees)\n");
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
