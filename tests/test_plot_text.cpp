// Text that plots (issue 33 §4): the plotter file draws every annotation
// text (the scale bar's length, the legend's names, the labels) in
// single-stroke Hershey glyphs, in the annotations' pen, where and as large
// as the SVG puts its <text>; still no <text>, no fills; a character the
// font lacks becomes '?'.
#include <gtest/gtest.h>

#include <cairo.h>
#include <pugixml.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "output/hershey_text.h"
#include "output/plot_writer.h"
#include "output/writer.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

constexpr double kMmPerPt = 25.4 / 72.0;
using Pt = std::array<double, 2>;

const char* kMissingFont =
    "no Hershey font: install libhersheyfont-dev and hershey-fonts-data (scripts/install-deps.sh), "
    "reconfigure, rebuild";

// "M1 2L3 4 5 6M7 8h0" → subpaths, millimetres (the plot writer's syntax).
std::vector<std::vector<Pt>> subpaths(const std::string& d) {
  std::vector<std::vector<Pt>> out;
  std::string spaced;
  for (char c : d) spaced += (c == 'M' || c == 'L') ? std::string(" ") + c + " " : std::string(1, c);
  std::istringstream in(spaced);
  std::string tok;
  std::vector<double> xy;
  while (in >> tok) {
    if (tok == "M") out.emplace_back();
    if (tok == "M" || tok == "L") continue;
    if (tok.size() > 2 && tok.compare(tok.size() - 2, 2, "h0") == 0) tok.resize(tok.size() - 2);
    xy.push_back(std::stod(tok));
    if (xy.size() == 2) out.back().push_back({xy[0], xy[1]}), xy.clear();
  }
  return out;
}

// DejaVu Sans (the SVG's font) as Cairo sets it: the advance of `text` at
// `size`, for the box the SVG's text takes.
double dejaVuAdvance(const std::string& text, double size) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 4, 4);
  cairo_t* c = cairo_create(s);
  cairo_select_font_face(c, kAnnotationFont, CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  cairo_set_font_size(c, size);
  cairo_text_extents_t e;
  cairo_text_extents(c, text.c_str(), &e);
  cairo_destroy(c);
  cairo_surface_destroy(s);
  return e.x_advance;
}

struct Box {
  double x0 = 1e9, y0 = 1e9, x1 = -1e9, y1 = -1e9;
  void add(const Pt& p) {
    x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]);
    y0 = std::min(y0, p[1]), y1 = std::max(y1, p[1]);
  }
  bool contains(const Pt& p) const { return p[0] >= x0 && p[0] <= x1 && p[1] >= y0 && p[1] <= y1; }
};

}  // namespace

TEST(PlotText, MapsWhatTheFontLacksToAQuestionMark) {
  const StrokeFont font;
  if (!font.available()) GTEST_SKIP() << kMissingFont;
  size_t replaced = 0;
  EXPECT_EQ(font.drawnText("50 mm", &replaced), "50 mm");
  EXPECT_EQ(replaced, 0u);
  EXPECT_EQ(font.drawnText("\xce\xa9 \xc3\xa9t\xc3\xa9\xff\t", &replaced), "? ?t???");  // "Ω été", a bad byte, a tab
  EXPECT_EQ(replaced, 5u);
  // As tall as DejaVu Sans's capitals and about as wide.
  const double size = 10;
  TextMark h{{0, 100}, float(size), "H", TextMark::Anchor::Start};
  Box b;
  for (const auto& line : font.strokes(h))
    for (const PagePoint& p : line) b.add({p[0], p[1]});
  EXPECT_NEAR(b.y0, 100 - 0.729 * size, 1e-3);
  EXPECT_NEAR(b.y1, 100, 1e-3);
  for (const char* word : {"50 mm", "bone", "front", "Hamburgefonstiv"}) {
    const double ratio = font.advance(word, size) / dejaVuAdvance(word, size);
    std::printf("PlotText: \"%s\" Hershey/DejaVu Sans advance %.3f\n", word, ratio);
    EXPECT_GT(ratio, 0.9) << word;
    EXPECT_LT(ratio, 1.12) << word;
  }
  // Anchors: the middle and end of the whole advance.
  TextMark mid = h, end = h;
  mid.anchor = TextMark::Anchor::Middle, end.anchor = TextMark::Anchor::End;
  const double w = font.advance("H", size);
  EXPECT_NEAR(font.strokes(mid)[0][0][0] + 0.5 * w, font.strokes(h)[0][0][0], 1e-3);
  EXPECT_NEAR(font.strokes(end)[0][0][0] + w, font.strokes(h)[0][0][0], 1e-3);
}

TEST(PlotText, EveryAnnotationTextIsPlottedWhereTheSvgPutsIt) {
  const StrokeFont font;
  if (!font.available()) GTEST_SKIP() << kMissingFont;
  // The sphere phantom from the front with a scale bar, a legend and a
  // label whose first character the font lacks.
  const std::string scene =
      "seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 64\n[camera]\nazimuth = 0\nelevation = 0\n"
      "[output]\nfiles = [\"a.svg\"]\nwidth_mm = 80\nheight_mm = 80\n"
      "[[swarm]]\nname = \"ball\"\nfilter = true\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\n"
      "step = 0.02\n[swarm.visualiser]\ntype = \"Dots\"\n[annotations]\n"
      "scale_bar = { length_mm = 30, position = \"bottom-left\" }\nlegend = true\n"
      "[[annotations.label]]\ntext = \"\xce\xa9 front\"\nat = [31.5, 9.5, 31.5]\n";
  test::RanScene ran = test::runSceneText(scene, 2, Backend::Reference, "text.toml");
  const Drawing d = renderView(*ran.session, ran.scene, ran.volumes, sceneViews(ran.scene, ran.volumes).front(), 2);
  const std::string dir = test::scratchDir();
  writeDrawing(d, dir + "/a.svg");
  PlotStats st;
  writePlotterSvg(d, dir + "/a.plot.svg", PlotOptions{}, &st);
  writePlotterSvg(d, dir + "/b.plot.svg", PlotOptions{});
  EXPECT_EQ(readFileText(dir + "/a.plot.svg"), readFileText(dir + "/b.plot.svg")) << "the same bytes run to run";
  EXPECT_EQ(st.textsDropped, 0u);
  EXPECT_EQ(st.textsPlotted, 3u);
  EXPECT_EQ(st.charsReplaced, 1u);
  EXPECT_NE(plotSummary(st, PlotOptions{}).find("1 character the plotter font lacks drawn as '?'"), std::string::npos);

  pugi::xml_document svg, plot;
  ASSERT_TRUE(svg.load_file((dir + "/a.svg").c_str()));
  ASSERT_TRUE(plot.load_file((dir + "/a.plot.svg").c_str()));
  EXPECT_TRUE(plot.select_nodes("//text").empty());
  for (auto n : plot.select_nodes("//*[@fill]")) EXPECT_STREQ(n.node().attribute("fill").value(), "none");
  const pugi::xml_node pen = plot.select_node("//g[@inkscape:label]").node().parent().last_child();
  ASSERT_EQ(std::string(pen.attribute("inkscape:label").value()).find("annotations"), 2u) << "the last pen";
  std::vector<std::vector<Pt>> paths;
  for (pugi::xml_node p : pen.children("path"))
    for (auto& s : subpaths(p.attribute("d").value())) paths.push_back(std::move(s));

  std::vector<std::string> seen;
  for (auto x : svg.select_nodes("//text")) {
    const pugi::xml_node t = x.node();
    const std::string text = t.text().get();
    seen.push_back(text);
    const double size = t.attribute("font-size").as_double();
    const std::string anchor = t.attribute("text-anchor").value();
    const double w = dejaVuAdvance(text, size);
    double left = t.attribute("x").as_double();
    if (anchor == "middle") left -= 0.5 * w;
    if (anchor == "end") left -= w;
    const double base = t.attribute("y").as_double();
    // Where the SVG's text is, mm: its advance across, cap height to
    // baseline down; strokes that lie wholly within it (a generous margin
    // for descenders and the fonts' differing widths) are its glyphs.
    const Box want{left * kMmPerPt, (base - 0.729 * size) * kMmPerPt, (left + w) * kMmPerPt, base * kMmPerPt};
    const double em = size * kMmPerPt;
    const Box near{want.x0 - 0.3 * em, want.y0 - 0.3 * em, want.x1 + 0.3 * em, want.y1 + 0.4 * em};
    Box got;
    size_t strokes = 0;
    for (const auto& s : paths)
      if (s.size() >= 2 && std::all_of(s.begin(), s.end(), [&](const Pt& p) { return near.contains(p); })) {
        ++strokes;
        for (const Pt& p : s) got.add(p);
      }
    ASSERT_GT(strokes, 0u) << text;
    const double dx = 0.5 * (got.x0 + got.x1) - 0.5 * (want.x0 + want.x1);
    const double dy = 0.5 * (got.y0 + got.y1) - 0.5 * (want.y0 + want.y1);
    std::printf("PlotText: \"%s\" %.1f pt %s: strokes' box centre off the SVG text's by %.3f, %.3f mm (%.2f x %.2f mm, "
                "SVG %.2f x %.2f)\n",
                text.c_str(), size, anchor.empty() ? "start" : anchor.c_str(), dx, dy, got.x1 - got.x0,
                got.y1 - got.y0, want.x1 - want.x0, want.y1 - want.y0);
    EXPECT_LT(std::abs(dx), 0.1 * em + 0.05 * (want.x1 - want.x0)) << text;
    EXPECT_LT(std::abs(dy), 0.15 * em) << text;
    EXPECT_NEAR(got.x1 - got.x0, want.x1 - want.x0, 0.25 * em + 0.1 * (want.x1 - want.x0)) << text;
    // Every stroke of the text as the font draws it is in the file (merged
    // paths keep their points).
    TextMark m{{float(t.attribute("x").as_double()), float(base)}, float(size), text,
               anchor == "middle" ? TextMark::Anchor::Middle : anchor == "end" ? TextMark::Anchor::End
                                                                                : TextMark::Anchor::Start};
    size_t missing = 0, total = 0;
    for (const auto& line : font.strokes(m))
      for (const PagePoint& p : line) {
        ++total;
        const Pt mm{p[0] * kMmPerPt, p[1] * kMmPerPt};
        bool found = false;
        for (const auto& s : paths)
          for (const Pt& q : s) found = found || std::hypot(q[0] - mm[0], q[1] - mm[1]) < 0.002;
        missing += !found;
      }
    EXPECT_GT(total, 10u) << text;
    EXPECT_EQ(missing, 0u) << text << ": glyph points not plotted";
  }
  std::sort(seen.begin(), seen.end());
  EXPECT_EQ(seen, (std::vector<std::string>{"30 mm", "ball", "\xce\xa9 front"}));
}

TEST(PlotText, WithoutTheFontTheTextIsLeftOutAndCounted) {
  Drawing d;
  d.layers.push_back({"ball"});
  AnnotationGroup bar;
  bar.id = "scale-bar";
  bar.marks.stroke({{20, 200}, {120, 200}}, 1.0f, Colour{0, 0, 0, 1}, 0);
  bar.texts.push_back({{70, 197}, 8, "50 mm", TextMark::Anchor::Middle});
  d.annotations.push_back(bar);
  const std::string dir = test::scratchDir();
  PlotOptions o;
  o.hersheyDir = dir + "/none";
  PlotStats st;
  writePlotterSvg(d, dir + "/n.plot.svg", o, &st);
  EXPECT_EQ(st.textsDropped, 1u);
  EXPECT_EQ(st.paths, 1u) << "the bar only";
  EXPECT_NE(plotSummary(st, o).find("1 text (no Hershey font)"), std::string::npos);
  if (!StrokeFont().available()) GTEST_SKIP() << kMissingFont;
  writePlotterSvg(d, dir + "/y.plot.svg", PlotOptions{}, &st);
  EXPECT_EQ(st.textsDropped, 0u);
  EXPECT_GT(st.paths, 5u) << "the bar and \"50 mm\"'s strokes";
}
