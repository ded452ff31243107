// bench plot: the pen plotter's SVG (output/plot_writer.h, docs/plotter.md)
// of one scene's drawing. The scene (default samples/lidc2-four-swarms.toml)
// is rendered once through the library as `render` does it; then writing
// the .plot.svg is timed (`write_plot_s`, the median of --runs, merging and
// ordering included; `order_s` is those alone, `order_s_per_100k` per 100k
// paths), with the pen-up travel of the chosen order (`pen_up_mm`) and of
// the same marks in the drawing's own order (`pen_up_naive_mm`) and their
// ratio. --work sets the improvement's work per path (0 = greedy nearest
// neighbour only), so one run can compare them; --synthetic N times a
// scattered drawing of N marks instead of a scene, for the ordering's cost
// at scale. A command, not a test.
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>
#include <random>

#include "bench_support.h"
#include "output/writer.h"
#include "scene/runner.h"

namespace vf::cli {

namespace {

struct PlotBenchArgs {
  std::string scene, keep;
  std::vector<std::string> set;
  std::vector<size_t> work{PlotOptions{}.improveWork};
  int runs = 3, threads = 0;
  size_t synthetic = 0;
  double mergeMm = PlotOptions{}.mergeMm, speed = PlotOptions{}.speedMmS;
  bool json = false;
};

struct Row {
  size_t work = 0, marks = 0, paths = 0, taps = 0, lifts = 0, fills = 0, texts = 0;
  double write = 0, order = 0, penDown = 0, penUp = 0, penUpNaive = 0, minutes = 0, fileMb = 0;
  double ratio() const { return penUpNaive > 0 ? penUp / penUpNaive : 0.0; }
  double orderPer100k() const { return paths ? order * 1e5 / double(paths) : 0.0; }
};

std::string defaultScene() {
  namespace fs = std::filesystem;
  const fs::path rel = "samples/lidc2-four-swarms.toml";
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  // build/volumeflies → <project>/samples
  for (const fs::path& c : {rel, ec ? rel : exe.parent_path().parent_path() / rel})
    if (fs::exists(c)) return c.lexically_normal().string();
  badInput("bench plot: the default scene samples/lidc2-four-swarms.toml was not found; give --scene FILE");
}

// The scene's drawing in its first view, as `render` makes it.
Drawing renderScene(Session& session, const std::string& file, const std::vector<std::string>& set, int threads) {
  Progress& progress = session.progress();
  Scene scene = parseSceneFile(file, session.limits(), set);
  const SceneVolumes volumes = loadSceneVolumes(session, scene, threads);
  RunOptions opt;
  opt.threads = threads;
  runScripts(session, scene, volumes, opt);
  const View view = sceneViews(scene, volumes).front();
  progress.begin("draw");
  Drawing d = renderView(session, scene, volumes, view, threads);
  progress.end(std::to_string(d.markCount()) + " marks");
  return d;
}

// N marks scattered over a 150 mm page in three pens: dots, short strokes
// (hatches) and random walks cut into pieces that meet end to end (contours
// as traced), all in a random order as visualisers emit them.
Drawing syntheticDrawing(size_t n) {
  Drawing d;
  d.width = d.height = 150 * 72 / 25.4;
  d.clip = {0, 0, d.width, d.height};
  d.layers = {{"dots"}, {"hatches"}, {"walks"}};
  std::mt19937_64 rng(1);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * double(rng() >> 11) * 0x1.0p-53; };
  const Colour ink{0.1, 0.1, 0.1, 1};
  PagePoint walk{float(u(0, d.width)), float(u(0, d.height))};
  for (size_t i = 0; i < n; ++i) {
    const uint16_t layer = uint16_t(i % 3);
    MarkList one;
    if (layer == 0) {
      one.dot(float(u(0, d.width)), float(u(0, d.height)), 0.3f, ink, 0);
    } else if (layer == 1) {
      const double x = u(0, d.width), y = u(0, d.height), a = u(0, 6.283);
      one.stroke({{float(x), float(y)}, {float(x + 4 * std::cos(a)), float(y + 4 * std::sin(a))}}, 0.5f, ink, 0);
    } else {
      if (i % 60 == 2) walk = {float(u(0, d.width)), float(u(0, d.height))};
      std::vector<PagePoint> pts{walk};
      for (int k = 0; k < 4; ++k) {
        walk = {std::clamp(float(walk[0] + u(-2, 2)), 0.0f, float(d.width)),
                std::clamp(float(walk[1] + u(-2, 2)), 0.0f, float(d.height))};
        pts.push_back(walk);
      }
      one.stroke(pts, 0.5f, ink, 0);
    }
    d.marks.append(one.marks[0], one, layer);
  }
  // Shuffled, as a visualiser's particle order is.
  MarkList shuffled;
  std::vector<size_t> order(d.marks.size());
  for (size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::shuffle(order.begin(), order.end(), rng);
  for (size_t i : order) shuffled.append(d.marks.marks[i], d.marks, d.marks.marks[i].layer);
  d.marks = std::move(shuffled);
  return d;
}

Row measure(const PlotBenchArgs& a, const Drawing& d, size_t work, const std::string& file) {
  WriteOptions wo;
  PlotStats st;
  wo.plot.mergeMm = a.mergeMm;
  wo.plot.speedMmS = a.speed;
  wo.plot.improveWork = work;
  wo.plotStats = &st;
  std::vector<double> tWrite, tOrder;
  for (int run = 0; run < a.runs; ++run) {
    const auto t0 = Clock::now();
    writeDrawing(d, file, wo);
    tWrite.push_back(secondsSince(t0));
    tOrder.push_back(st.orderSeconds);
  }
  Row r;
  r.work = work;
  r.marks = d.markCount();
  r.paths = st.paths;
  r.taps = st.dots;
  r.lifts = st.lifts;
  r.fills = st.fillsDropped;
  r.texts = st.textsDropped;
  r.write = median(tWrite);
  r.order = median(tOrder);
  r.penDown = st.penDownMm;
  r.penUp = st.penUpMm;
  r.penUpNaive = st.penUpNaiveMm;
  r.minutes = st.seconds / 60;
  r.fileMb = double(std::filesystem::file_size(file)) / 1e6;
  return r;
}

void runPlotBench(const PlotBenchArgs& a, const Common& common) {
  Session& session = common.session;
  session.progress().setQuiet(common.quiet);
  const std::string scene = a.synthetic ? "synthetic" : a.scene.empty() ? defaultScene() : a.scene;
  const int threads = resolveThreads(a.threads);
  const Drawing d = a.synthetic ? syntheticDrawing(a.synthetic) : renderScene(session, scene, a.set, threads);
  std::string dir = (std::filesystem::temp_directory_path() / "volumeflies-bench-plot-XXXXXX").string();
  if (!mkdtemp(dir.data())) badInput("bench plot: cannot create a temporary folder under " + dir);
  const std::string file = dir + "/bench.plot.svg";
  std::vector<Row> rows;
  for (size_t work : a.work) {
    session.progress().begin("plot, work " + std::to_string(work) + " per path");
    rows.push_back(measure(a, d, work, file));
    session.progress().end(std::to_string(rows.back().paths) + " paths");
  }
  if (!a.keep.empty()) std::filesystem::copy_file(file, a.keep, std::filesystem::copy_options::overwrite_existing);
  std::error_code ec;
  std::filesystem::remove_all(dir, ec);
  if (a.json) {
    Json j;
    j["scene"] = scene;
    j["runs"] = a.runs;
    j["threads"] = threads;
    j["merge_mm"] = a.mergeMm;
    j["speed_mm_s"] = a.speed;
    printBenchJson(j, rows, [](const Row& r) {
      return Json{{"work", r.work}, {"marks", r.marks}, {"paths", r.paths}, {"pen_taps", r.taps},
                  {"lifts", r.lifts}, {"fills_dropped", r.fills}, {"texts_dropped", r.texts},
                  {"write_plot_s", r.write}, {"order_s", r.order}, {"order_s_per_100k", r.orderPer100k()},
                  {"pen_down_mm", r.penDown}, {"pen_up_mm", r.penUp}, {"pen_up_naive_mm", r.penUpNaive},
                  {"pen_up_ratio", r.ratio()}, {"plot_min", r.minutes}, {"file_mb", r.fileMb}};
    });
    return;
  }
  printBenchTable(
      formatted("scene %s, merge %g mm, %g mm/s, median of %d runs", scene.c_str(), a.mergeMm, a.speed, a.runs),
      {{5, "work"}, {8, "marks"}, {8, "paths"}, {8, "taps"}, {13, "write_plot_s"}, {8, "order_s"}, {9, "s/100k"},
       {12, "pen_down_mm"}, {10, "pen_up_mm"}, {16, "pen_up_naive_mm"}, {6, "ratio"}, {9, "plot_min"}, {8, "file_mb"}},
      rows,
      [](const Row& r) {
        std::printf("%5zu %8zu %8zu %8zu %13.3f %8.3f %9.3f %12.0f %10.0f %16.0f %6.3f %9.1f %8.2f\n", r.work, r.marks,
                    r.paths, r.taps, r.write, r.order, r.orderPer100k(), r.penDown, r.penUp, r.penUpNaive, r.ratio(),
                    r.minutes, r.fileMb);
      },
      "(work: improvement steps per path, 0 = nearest neighbour only; paths after merging, taps among them; "
      "write_plot_s: the whole .plot.svg; order_s: merging and ordering alone, s/100k per 100k paths; "
      "ratio = pen_up_mm / pen_up_naive_mm, the drawing's own order; plot_min: the estimate at the speed, "
      "0.15 s a lift)");
}

}  // namespace

void addPlotBench(CLI::App* bench, Common& common) {
  auto a = std::make_shared<PlotBenchArgs>();
  auto* c = bench->add_subcommand("plot", "a scene's pen plotter SVG: write time, ordering time, pen-up travel");
  c->add_option("--scene", a->scene, "scene file (default samples/lidc2-four-swarms.toml)");
  c->add_option("--synthetic", a->synthetic, "instead of a scene, N scattered marks (dots, hatches, cut walks)");
  c->add_option("--set", a->set, "override a scene key, KEY.PATH=VALUE; repeatable");
  c->add_option("--work", a->work, "improvement work per path, one row each (0 = nearest neighbour only)")
      ->capture_default_str();
  c->add_option("--merge-mm", a->mergeMm, "join polylines whose ends are this close")->capture_default_str();
  c->add_option("--speed", a->speed, "pen speed for the estimate, mm/s")->capture_default_str();
  c->add_option("--runs", a->runs, "runs per figure; the median is reported")
      ->check(CLI::Range(1, 50))
      ->capture_default_str();
  c->add_option("--threads", a->threads, "worker threads for rendering the scene (0 = all cores)");
  c->add_option("--keep", a->keep, "also copy the (last) plotter file here");
  c->add_flag("--json", a->json, "machine-readable output");
  c->callback([a, &common] { runPlotBench(*a, common); });
}

}  // namespace vf::cli
