// The pen plotter's SVG (output/plot_writer.h): millimetres, strokes only,
// one Inkscape layer per pen named as the AxiDraw extension reads them,
// every dot a pen tap, strokes merged end to end and cut at the printable
// box, an order with far less pen-up travel than the paint order, the same
// bytes every time and a clear error for a file that cannot be written; on
// hand-built drawings and on the phantom head.
#include <pugixml.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "output/plot_order.h"
#include "output/plot_writer.h"
#include "output/writer.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

const double kPt = 72.0 / 25.4;  // points per millimetre
const Colour kInk{0.1, 0.2, 0.3, 1};

// One subpath of a plotter file, millimetres; `tap` for "M x y h0".
struct Subpath {
  std::vector<std::array<double, 2>> pts;
  bool tap = false;
};

struct Pen {
  std::string id, label, stroke;
  std::vector<Subpath> paths;
};

// "M1 2L3 4 5 6M7 8h0" → subpaths (the writer's own syntax only).
std::vector<Subpath> parsePath(const std::string& d) {
  std::vector<Subpath> out;
  std::string spaced;
  for (char c : d) spaced += (c == 'M' || c == 'L') ? std::string(" ") + c + " " : std::string(1, c);
  std::istringstream in(spaced);
  std::string tok;
  std::vector<double> coords;
  while (in >> tok) {
    if (tok == "M") {
      out.emplace_back();
      continue;
    }
    if (tok == "L") continue;
    const bool tap = tok.size() > 2 && tok.compare(tok.size() - 2, 2, "h0") == 0;
    coords.push_back(std::stod(tap ? tok.substr(0, tok.size() - 2) : tok));
    if (coords.size() == 2) out.back().pts.push_back({coords[0], coords[1]}), coords.clear();
    out.back().tap = out.back().tap || tap;
  }
  EXPECT_TRUE(coords.empty()) << d;
  return out;
}

struct PlotFile {
  pugi::xml_document doc;
  std::vector<Pen> pens;
};

void readPlot(const std::string& path, PlotFile& f) {
  ASSERT_TRUE(f.doc.load_file(path.c_str())) << path;
  for (pugi::xml_node g : f.doc.child("svg").children("g")) {
    Pen pen{g.attribute("id").value(), g.attribute("inkscape:label").value(), g.attribute("stroke").value(), {}};
    EXPECT_STREQ(g.attribute("inkscape:groupmode").value(), "layer");
    for (pugi::xml_node p : g.children("path"))
      for (Subpath& s : parsePath(p.attribute("d").value())) pen.paths.push_back(std::move(s));
    f.pens.push_back(std::move(pen));
  }
}

// Anything a plotter file must not hold: fills, clip paths, rectangles.
void expectStrokesOnly(const pugi::xml_document& doc) {
  for (const char* name : {"rect", "clipPath", "polygon", "circle", "defs", "text"})
    EXPECT_TRUE(doc.select_nodes((std::string("//") + name).c_str()).empty()) << name;
  EXPECT_TRUE(doc.select_nodes("//*[@clip-path]").empty());
  for (auto n : doc.select_nodes("//*[@fill]")) EXPECT_STREQ(n.node().attribute("fill").value(), "none");
}

// A page of w × h mm with the printable box `margin` mm in, layers named.
Drawing page(double w, double h, double margin, std::vector<std::string> layers) {
  Drawing d;
  d.width = w * kPt;
  d.height = h * kPt;
  d.clip = {margin * kPt, margin * kPt, (w - 2 * margin) * kPt, (h - 2 * margin) * kPt};
  for (auto& n : layers) d.layers.push_back({n});
  return d;
}

void addDot(Drawing& d, uint16_t layer, double xMm, double yMm, double radiusMm = 0.2, Colour c = kInk) {
  MarkList one;
  one.dot(float(xMm * kPt), float(yMm * kPt), float(radiusMm * kPt), c, 0);
  d.marks.append(one.marks[0], one, layer);
}

void addStroke(Drawing& d, uint16_t layer, std::vector<std::array<double, 2>> mm, double widthMm = 0.3) {
  std::vector<PagePoint> pts;
  for (auto& p : mm) pts.push_back({float(p[0] * kPt), float(p[1] * kPt)});
  MarkList one;
  one.stroke(pts, float(widthMm * kPt), kInk, 0);
  d.marks.append(one.marks[0], one, layer);
}

// Writes the plotter file `name` in `dir`; returns its path.
std::string plot(const Drawing& d, const std::string& dir, const std::string& name, PlotStats* st = nullptr,
                 PlotOptions o = {}) {
  const std::string path = dir + "/" + name;
  writePlotterSvg(d, path, o, st);
  return path;
}

// Dots and hatches scattered over a 150 mm page in a random order, as a
// visualiser emits them.
Drawing scattered(size_t n, uint64_t seed = 7) {
  Drawing d = page(150, 150, 0, {"dots", "hatches"});
  std::mt19937_64 rng(seed);
  auto u = [&](double lo, double hi) { return lo + (hi - lo) * double(rng() >> 11) * 0x1.0p-53; };
  for (size_t i = 0; i < n; ++i) {
    const double x = u(1, 149), y = u(1, 149);
    if (i % 2) addDot(d, 0, x, y);
    else addStroke(d, 1, {{x, y}, {x + u(-1, 1), y + u(-1, 1)}});
  }
  return d;
}

}  // namespace

TEST(PlotWriter, MillimetresStrokesOnlyOneLayerPerPenEveryDotATap) {
  const std::string dir = test::scratchDir();
  Drawing d = page(100, 80, 5, {"bone", "skin"});
  addDot(d, 1, 20, 30, 0.25, Colour{0.9, 0.6, 0.6, 1});
  addStroke(d, 0, {{10, 10}, {50, 10}, {50, 40}});
  addDot(d, 1, 40, 30, 0.25, Colour{0.8, 0.5, 0.5, 1});  // a darker tone of the same pen
  addDot(d, 1, 60, 50, 0.25, Colour{0.9, 0.6, 0.6, 1});
  addDot(d, 1, 2, 2);  // in the margin: dropped
  MarkList fill;
  fill.fill({{0, 0}, {100, 0}, {100, 100}}, kInk, 0);
  d.marks.append(fill.marks[0], fill, 0);
  AnnotationGroup bar;  // a scale bar's line and its text
  bar.id = "scale-bar";
  bar.marks.stroke({{float(10 * kPt), float(70 * kPt)}, {float(30 * kPt), float(70 * kPt)}}, 1.0f, kInk, 0);
  bar.texts.push_back({{float(10 * kPt), float(68 * kPt)}, 8, "20 mm"});
  d.annotations.push_back(bar);
  PlotStats st;
  PlotFile f;
  PlotOptions noFont;  // the text left out, as without the Hershey font (test_plot_text.cpp plots it)
  noFont.hersheyDir = "/nonexistent";
  readPlot(plot(d, dir, "a.plot.svg", &st, noFont), f);
  pugi::xml_node svg = f.doc.child("svg");
  EXPECT_STREQ(svg.attribute("width").value(), "100mm");
  EXPECT_STREQ(svg.attribute("height").value(), "80mm");
  EXPECT_STREQ(svg.attribute("viewBox").value(), "0 0 100 80");
  expectStrokesOnly(f.doc);
  ASSERT_EQ(f.pens.size(), 3u);
  EXPECT_EQ(f.pens[0].label, "1 bone");
  EXPECT_EQ(f.pens[1].label, "2 skin");
  EXPECT_EQ(f.pens[2].label, "3 annotations");
  EXPECT_EQ(f.pens[0].id, "pen-1");
  EXPECT_EQ(f.pens[1].stroke, "#e69999");  // the most common of its colours
  EXPECT_EQ(st.fillsDropped, 1u);
  EXPECT_EQ(st.textsDropped, 1u);
  EXPECT_EQ(st.pens, 3u);
  EXPECT_EQ(st.dots, 3u);
  EXPECT_EQ(st.paths, 5u);
  EXPECT_EQ(st.lifts, 5u);
  // The skin's three dots are taps at their centres, in mm; the bone's
  // stroke is one polyline.
  std::set<std::pair<double, double>> taps;
  for (const Subpath& s : f.pens[1].paths) {
    EXPECT_TRUE(s.tap);
    ASSERT_EQ(s.pts.size(), 1u);
    taps.insert({s.pts[0][0], s.pts[0][1]});
  }
  EXPECT_EQ(taps, (std::set<std::pair<double, double>>{{20, 30}, {40, 30}, {60, 50}}));
  ASSERT_EQ(f.pens[0].paths.size(), 1u);
  EXPECT_FALSE(f.pens[0].paths[0].tap);
  EXPECT_EQ(f.pens[0].paths[0].pts.size(), 3u);
  EXPECT_NEAR(st.penDownMm, 70 + 20, 1e-3);
  // The dots' width is their diameter, the stroke's its width.
  EXPECT_NEAR(std::stod(f.doc.select_node("//g[@id='pen-2']").node().attribute("stroke-width").value()), 0.5, 0.005);
  EXPECT_NEAR(std::stod(f.doc.select_node("//g[@id='pen-1']").node().attribute("stroke-width").value()), 0.3, 0.001);
  const std::string summary = plotSummary(st, PlotOptions{});
  EXPECT_EQ(summary.rfind("plot: 3 pens, 5 paths (3 pen taps), pen down 90 mm, pen up ", 0), 0u) << summary;
  EXPECT_NE(summary.find("left out (strokes only): 1 fill, 1 text"), std::string::npos) << summary;
}

TEST(PlotWriter, MergesPolylinesThatMeetWithinTheTolerance) {
  const std::string dir = test::scratchDir();
  Drawing d = page(100, 100, 0, {"lines"});
  addStroke(d, 0, {{30, 50}, {40, 50}});
  addStroke(d, 0, {{10, 50}, {20, 50}});
  addStroke(d, 0, {{29.95, 50}, {20.02, 50}});  // meets both, drawn the other way
  addStroke(d, 0, {{40.5, 50}, {60, 50}});      // 0.5 mm from the first: kept apart
  addStroke(d, 0, {{10, 60}, {20, 60}}, 0.5);   // meets nothing
  PlotStats st, none;
  PlotFile f;
  readPlot(plot(d, dir, "m.plot.svg", &st), f);
  EXPECT_EQ(st.paths, 3u);
  ASSERT_EQ(f.pens.size(), 1u);
  size_t joined = 0;
  for (const Subpath& s : f.pens[0].paths)
    if (s.pts.size() == 6) {
      ++joined;
      const double a = std::min(s.pts.front()[0], s.pts.back()[0]), b = std::max(s.pts.front()[0], s.pts.back()[0]);
      EXPECT_EQ(a, 10);
      EXPECT_EQ(b, 40);
    }
  EXPECT_EQ(joined, 1u);
  PlotOptions exact;
  exact.mergeMm = 0;
  plot(d, dir, "m0.plot.svg", &none, exact);
  EXPECT_EQ(none.paths, 5u);
  // Two halves of a ring become one closed loop.
  PenPaths halves;
  const std::vector<PagePoint> top{{0, 0}, {1, 1}, {2, 0}}, bottom{{2.05f, 0}, {1, -1}, {0, 0}};
  halves.add(top.data(), 3, 0.3f);
  halves.add(bottom.data(), 3, 0.3f);
  const PenPaths ring = mergePaths(halves, 0.1);
  ASSERT_EQ(ring.paths.size(), 1u);
  EXPECT_TRUE(ring.paths[0].closed);
  EXPECT_EQ(ring.paths[0].count, 5u);
}

TEST(PlotWriter, StrokesAreCutAtThePrintableBox) {
  const std::string dir = test::scratchDir();
  Drawing d = page(100, 100, 10, {"lines"});
  addStroke(d, 0, {{0, 50}, {100, 50}});                        // across: one piece, 10..90
  addStroke(d, 0, {{20, 20}, {20, 0}, {40, 0}, {40, 20}});      // out and back in: two pieces
  addStroke(d, 0, {{95, 95}, {99, 95}});                        // wholly outside
  PlotStats st;
  PlotFile f;
  readPlot(plot(d, dir, "c.plot.svg", &st), f);
  ASSERT_EQ(f.pens.size(), 1u);
  EXPECT_EQ(st.paths, 3u);
  std::vector<double> xs;
  for (const Subpath& s : f.pens[0].paths)
    for (const auto& p : s.pts) {
      EXPECT_GE(p[0], 10);
      EXPECT_LE(p[0], 90);
      EXPECT_GE(p[1], 10);
      EXPECT_LE(p[1], 90);
      xs.push_back(p[0]);
    }
  EXPECT_NE(std::find(xs.begin(), xs.end(), 10.0), xs.end());
  EXPECT_NE(std::find(xs.begin(), xs.end(), 90.0), xs.end());
  EXPECT_NEAR(st.penDownMm, 80 + 10 + 10, 1e-3);
}

TEST(PlotWriter, TheOrderCutsPenUpTravelAndVisitsEveryPathOnce) {
  const std::string dir = test::scratchDir();
  const Drawing d = scattered(4000);
  PlotStats st, greedy;
  PlotOptions nn;
  nn.improveWork = 0;
  plot(d, dir, "o.plot.svg", &st);
  plot(d, dir, "g.plot.svg", &greedy, nn);
  EXPECT_EQ(st.paths, greedy.paths);
  EXPECT_GT(st.penUpNaiveMm, 0);
  EXPECT_LT(st.penUpMm, 0.1 * st.penUpNaiveMm) << st.penUpMm << " of " << st.penUpNaiveMm;
  EXPECT_LT(st.penUpMm, greedy.penUpMm);
  EXPECT_NEAR(st.penDownMm, greedy.penDownMm, 1e-6 * st.penDownMm);
  EXPECT_NEAR(st.seconds, plotSeconds(st.penDownMm, st.penUpMm, st.lifts, PlotOptions{}), 1e-9);

  // On the paths themselves: a permutation, loops entered at a vertex, and
  // never worse than the paint order on a drawing that is already ordered.
  PenPaths p;
  std::vector<PagePoint> ring{{5, 5}, {6, 5}, {6, 6}, {5, 6}};
  p.add(ring.data(), ring.size(), 0.3f, true);
  for (int k = 0; k < 20; ++k) {
    const PagePoint a{float(k), 0}, b{float(k) + 0.5f, 0};
    const std::vector<PagePoint> seg{a, b};
    p.add(seg.data(), 2, 0.3f);
  }
  const PagePoint home{0, 0};
  const auto order = orderPaths(p, home);
  std::set<uint32_t> seen;
  for (const PenVisit& v : order) seen.insert(v.path);
  EXPECT_EQ(seen.size(), p.paths.size());
  EXPECT_EQ(order.size(), p.paths.size());
  EXPECT_LE(penUpLength(p, order, home), penUpLength(p, paintOrder(p), home) + 1e-9);

  // Coincident taps (a stipple's duplicates) cost a leaf each, not a scan of
  // the cluster: 20,000 of them order in milliseconds, not seconds.
  PenPaths same;
  const PagePoint c{5, 5};
  for (int k = 0; k < 20000; ++k) same.add(&c, 1, 0.3f);
  const auto piled = orderPaths(same, home);
  EXPECT_EQ(piled.size(), same.paths.size());
  EXPECT_NEAR(penUpLength(same, piled, home), 2 * std::hypot(5.0, 5.0), 1e-4);
}

TEST(PlotWriter, TheSameDrawingGivesTheSameBytes) {
  const std::string dir = test::scratchDir();
  const Drawing d = scattered(1500, 3);
  const std::string a = plot(d, dir, "x.plot.svg");
  std::string b = a + ".again.plot.svg";
  writePlotterSvg(d, b, PlotOptions{});
  EXPECT_EQ(readFileText(a), readFileText(b));
}

TEST(PlotWriter, WriteDrawingRoutesPlotFilesAndBadPathsFailCleanly) {
  Drawing d = page(50, 50, 0, {"ink"});
  addDot(d, 0, 10, 10);
  addStroke(d, 0, {{5, 5}, {30, 30}});
  const std::string dir = test::scratchDir();
  PlotStats st;
  WriteOptions wo;
  wo.plotStats = &st;
  writeDrawing(d, dir + "/Upper.PLOT.SVG", wo);
  EXPECT_EQ(st.paths, 2u);
  EXPECT_NE(readFileText(dir + "/Upper.PLOT.SVG").find("width=\"50mm\""), std::string::npos);
  writeDrawing(d, dir + "/plain.svg", wo);
  EXPECT_NE(readFileText(dir + "/plain.svg").find("clipPath"), std::string::npos);

  // A folder that is a file, and a name that is a folder: errors naming the
  // output, and no temporary file left behind.
  test::writeText(dir + "/file", "x");
  std::filesystem::create_directories(dir + "/taken.plot.svg");
  const auto before = std::distance(std::filesystem::directory_iterator(dir), {});
  test::expectBadInput([&] { writeDrawing(d, dir + "/file/x.plot.svg", wo); }, {"file/x.plot.svg", "cannot write"});
  test::expectBadInput([&] { writeDrawing(d, dir + "/taken.plot.svg", wo); }, {"taken.plot.svg", "cannot write"});
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir), {}), before);
  EXPECT_TRUE(std::filesystem::is_empty(dir + "/taken.plot.svg"));
  PlotOptions slow;
  slow.speedMmS = 0;
  test::expectBadInput([&] { writePlotterSvg(d, dir + "/s.plot.svg", slow); }, {"s.plot.svg", "speed"});
}

TEST(PlotWriter, PhantomHeadDotsAndContours) {
  const std::string dir = test::scratchDir();
  test::HeadScene h;
  h.size = 48;
  h.files = R"(["head.plot.svg"])";
  h.swarms[1].visualiser = "type = \"SilhouetteFollow\"\nthreshold = 0.3\n";
  const test::RanScene r = test::runSceneText(test::headSceneText(h));
  const Drawing d = renderView(*r.session, r.scene, r.volumes, sceneViews(r.scene, r.volumes).front(), 2);
  PlotStats st;
  PlotFile f;
  readPlot(plot(d, dir, "head.plot.svg", &st), f);
  EXPECT_STREQ(f.doc.child("svg").attribute("width").value(), "60mm");
  EXPECT_STREQ(f.doc.child("svg").attribute("viewBox").value(), "0 0 60 60");
  expectStrokesOnly(f.doc);
  ASSERT_EQ(f.pens.size(), 2u);
  EXPECT_EQ(f.pens[0].label, "1 skin");
  EXPECT_EQ(f.pens[1].label, "2 bone");
  EXPECT_EQ(f.pens[1].stroke, "#a02020");
  size_t taps = 0, lines = 0;
  for (const Pen& pen : f.pens)
    for (const Subpath& s : pen.paths) (s.tap ? taps : lines) += 1;
  EXPECT_EQ(taps, d.dotCount());  // every dot is in the box on this page
  EXPECT_EQ(taps, st.dots);
  EXPECT_GT(lines, 0u);
  EXPECT_EQ(taps + lines, st.paths);
  EXPECT_LT(st.penUpMm, 0.3 * st.penUpNaiveMm) << st.penUpMm << " of " << st.penUpNaiveMm;
}
