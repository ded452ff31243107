// Scenes end to end through the writers: Inkscape layers and depth order in
// the SVG, byte-identical SVG/PDF/PNG for every stipple visualiser and any
// thread count, the [output] page, margin and background options, copy_of
// swarms, and the BadInput messages of the new scene options.
#include <cairo.h>

#include <pugixml.hpp>

#include <algorithm>
#include <array>
#include <cctype>
#include <cstdio>
#include <filesystem>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <set>
#include <string>
#include <vector>

#include "core/file_io.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"
#include "volume/loaders/loaders.h"
#include "output/vdb_writer.h"
#include "output/dot_batches.h"
#include "output/writer.h"

using namespace vf;

namespace {

const double kPt = 72.0 / 25.4;  // points per millimetre

using Ran = test::RanScene;

Ran runScene(const std::string& text, int threads = 2) {
  return test::runSceneText(text, threads, Backend::Auto, "out.toml");
}

Drawing render(const Ran& r, int threads = 2) {
  return renderView(*r.session, r.scene, r.volumes, sceneViews(r.scene, r.volumes).front(), threads);
}

std::vector<std::string> write(const Ran& r, const Drawing& d, const std::string& dir) {
  RunOptions opt;
  opt.outDir = dir;
  return writeOutputs(*r.session, r.scene, d, opt);
}

// The sphere phantom as one swarm drawn by `visualiser` (the lines of its
// table after [swarm.visualiser]).
std::string sphereScene(const std::string& visualiser, const std::string& output = "", bool filter = true,
                        const std::string& light = "") {
  return R"(seed = 5
[volume]
phantom = "sphere"
size = 32
[camera]
azimuth = 20
elevation = 15
[output]
files = ["out.svg", "out.pdf", "out.png"]
width_mm = 50
height_mm = 50
dpi = 100
)" + output + "\n" + light + R"(
[[swarm]]
name = "ball"
colour = "#804020"
filter = )" + (filter ? "true" : "false") + R"(
[[swarm.script]]
type = "InitIsoBruteforce"
iso = "50%"
step = 0.03
[[swarm.script]]
type = "DistributeFloaters"
steps = 3
backend = "reference"
[swarm.visualiser]
)" + visualiser + "\n";
}

// The phantom head: skin (Stipple) and skull (StippleScaled), neither
// filtering, so the skull shows through the skin and the two interleave.
// `output` goes on in the [output] table.
std::string headScene(const std::string& output = "") {
  test::HeadScene h;
  h.size = 48;
  h.step = "0.02";
  h.dpi = 100;
  h.extra = output;
  h.swarms = {{"skin", "40", "", "", 0, "type = \"Stipple\"\nsize = \"0.25 mm\"\n"},
              {"skull", "200", "#a02020", "", 0, "type = \"StippleScaled\"\nmax_size = \"0.4 mm\"\n"}};
  return test::headSceneText(h);
}

// Dots in the SVG: zero-length round-capped subpaths "M x y h0", the dots
// of one size class in one <path> whose stroke-width is their diameter.
struct SvgDot {
  double x, y, diameter;
};
void collectDots(const pugi::xml_node& n, std::vector<SvgDot>& out) {
  for (const auto& child : n.children()) {
    if (std::string(child.name()) != "path") {
      collectDots(child, out);
      continue;
    }
    const std::string d = child.attribute("d").value();
    if (d.find("h0") == std::string::npos) continue;
    const double w = child.attribute("stroke-width").as_double();
    for (size_t at = d.find('M'); at != std::string::npos; at = d.find('M', at + 1)) {
      SvgDot dot{0, 0, w};
      std::sscanf(d.c_str() + at + 1, "%lf %lf", &dot.x, &dot.y);
      out.push_back(dot);
    }
  }
}
size_t countDots(const pugi::xml_node& n) {
  std::vector<SvgDot> dots;
  collectDots(n, dots);
  return dots.size();
}

struct SvgLayer {
  std::string id, label, clip;
  size_t dots;
  pugi::xml_node node;
};

std::vector<SvgLayer> svgLayers(const pugi::xml_document& doc) {
  std::vector<SvgLayer> out;
  for (const auto& g : doc.child("svg").children("g"))
    if (std::string(g.attribute("inkscape:groupmode").value()) == "layer")
      out.push_back({g.attribute("id").value(), g.attribute("inkscape:label").value(), g.attribute("clip-path").value(),
                     countDots(g), g});
  return out;
}

std::vector<std::string> labels(const std::vector<SvgLayer>& ls) {
  std::vector<std::string> out;
  for (const auto& l : ls) out.push_back(l.label);
  return out;
}

// The swarm a layer label names ("skin 3" -> "skin").
std::string swarmOfLabel(const std::string& label) {
  const auto sp = label.rfind(' ');
  if (sp == std::string::npos) return label;
  const std::string tail = label.substr(sp + 1);
  return std::all_of(tail.begin(), tail.end(), ::isdigit) ? label.substr(0, sp) : label;
}

// Premultiplied ARGB of one PNG pixel.
struct Pixel { int a, r, g, b; };
struct Png {
  int width = 0, height = 0;
  std::vector<uint32_t> px;
  Pixel at(int x, int y) const {
    const uint32_t v = px[size_t(y) * size_t(width) + size_t(x)];
    return {int(v >> 24), int((v >> 16) & 255), int((v >> 8) & 255), int(v & 255)};
  }
};
Png readPng(const std::string& path) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  Png p;
  if (cairo_surface_status(s) != CAIRO_STATUS_SUCCESS) {
    ADD_FAILURE() << "cannot read " << path;
    cairo_surface_destroy(s);
    return p;
  }
  cairo_surface_flush(s);
  // Cairo reads an opaque PNG back as RGB24, whose top byte is undefined.
  const cairo_format_t format = cairo_image_surface_get_format(s);
  EXPECT_TRUE(format == CAIRO_FORMAT_ARGB32 || format == CAIRO_FORMAT_RGB24) << format;
  const uint32_t opaque = format == CAIRO_FORMAT_RGB24 ? 0xff000000u : 0u;
  p.width = cairo_image_surface_get_width(s);
  p.height = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  for (int y = 0; y < p.height; ++y)
    for (int x = 0; x < p.width; ++x)
      p.px.push_back(reinterpret_cast<const uint32_t*>(data + size_t(y) * stride)[x] | opaque);
  cairo_surface_destroy(s);
  return p;
}

// The line of `text` where `needle` first occurs, as "file:N".
std::string lineOf(const std::string& file, const std::string& text, const std::string& needle) {
  const auto at = text.find(needle);
  EXPECT_NE(at, std::string::npos) << needle;
  return file + ":" + std::to_string(1 + std::count(text.begin(), text.begin() + long(at), '\n'));
}


}  // namespace

// ---------------------------------------------------------------------------
// Two swarms to SVG.

TEST(Output, TwoSwarmSvgHasAnInkscapeLayerPerRunInPaintOrder) {
  Ran r = runScene(headScene());
  const Drawing d = render(r);
  ASSERT_EQ(d.layers.size(), 2u);
  ASSERT_GT(test::layerMarks(d, 0).size(), 300u);
  ASSERT_GT(test::layerMarks(d, 1).size(), 300u) << "the skull shows through the unfiltered skin";
  const std::string dir = test::scratchDir();
  write(r, d, dir);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((dir + "/head.svg").c_str()));
  const pugi::xml_node svg = doc.child("svg");
  EXPECT_STREQ(svg.attribute("xmlns:inkscape").value(), "http://www.inkscape.org/namespaces/inkscape");
  EXPECT_STREQ(svg.attribute("width").value(), "170.079pt");
  EXPECT_STREQ(svg.attribute("viewBox").value(), "0 0 170.079 170.079");

  const auto layers = svgLayers(doc);
  const auto runs = d.runs();
  ASSERT_EQ(layers.size(), runs.size()) << "one layer group per run";
  // Each swarm's first run is labelled with its name, later ones "name 2", "name 3"...
  std::vector<int> seen(d.layers.size(), 0);
  std::set<std::string> ids;
  for (size_t k = 0; k < runs.size(); ++k) {
    const int n = ++seen[runs[k].layer];
    const std::string& name = d.layers[runs[k].layer].name;
    EXPECT_EQ(layers[k].label, n == 1 ? name : name + " " + std::to_string(n));
    EXPECT_EQ(swarmOfLabel(layers[k].label), name);
    EXPECT_EQ(layers[k].dots, runs[k].end - runs[k].begin) << "layer " << layers[k].label;
    EXPECT_EQ(layers[k].clip, "url(#printable)");
    EXPECT_TRUE(ids.insert(layers[k].id).second) << "duplicate id " << layers[k].id;
  }
  EXPECT_GE(seen[0], 1) << "both swarms are layers";
  EXPECT_GE(seen[1], 1);

  // The dots are the drawing's, each at its size class's diameter
  // (output/dot_batches.h): within a run of one colour a batch per size.
  std::vector<SvgDot> dots;
  collectDots(svg, dots);
  ASSERT_EQ(dots.size(), d.marks.size());
  std::vector<std::array<double, 3>> want, got;
  for (const auto& m : d.marks.marks)
    want.push_back({std::round(d.marks.point(m)[0] * 1000), std::round(d.marks.point(m)[1] * 1000),
                    std::round(dotDiameter(m.size) * 1000)});
  for (const auto& dot : dots) got.push_back({std::round(dot.x * 1000), std::round(dot.y * 1000), std::round(dot.diameter * 1000)});
  std::sort(want.begin(), want.end());
  std::sort(got.begin(), got.end());
  size_t off = 0;
  for (size_t i = 0; i < want.size(); ++i)
    for (int k = 0; k < 3; ++k) off += std::abs(want[i][k] - got[i][k]) > 1.0;
  EXPECT_EQ(off, 0u) << "dot centres and diameters within 0.001 pt";
  // The swarm's colour is set once, on its layer (the skull's one colour;
  // the skin's Stipple shades its ink, so its layer takes the commonest).
  for (const auto& l : layers) {
    EXPECT_FALSE(std::string(l.node.attribute("stroke").value()).empty()) << l.label;
    if (swarmOfLabel(l.label) == "skull") {
      EXPECT_STREQ(l.node.attribute("stroke").value(), "#a02020");
      for (const auto& path : l.node.children("path")) EXPECT_TRUE(path.attribute("stroke").empty());
    }
  }
}

TEST(Output, TheDepthOrderRuleIsVisibleInTheSvg) {
  Ran r = runScene(headScene("interleave = true\n"));
  const std::string dir = test::scratchDir();
  auto layersOf = [&](const Drawing& d) {
    writeDrawing(d, dir + "/x.svg");
    pugi::xml_document doc;
    EXPECT_TRUE(doc.load_file((dir + "/x.svg").c_str()));
    return labels(svgLayers(doc));
  };

  // Both depth-tested: skin and skull marks overlap at many depths, so the
  // two interleave: more than one layer per swarm.
  Drawing both = render(r);
  const auto interleaved = layersOf(both);
  EXPECT_GT(interleaved.size(), 2u);
  EXPECT_NE(std::find(interleaved.begin(), interleaved.end(), "skin 2"), interleaved.end());
  EXPECT_NE(std::find(interleaved.begin(), interleaved.end(), "skull 2"), interleaved.end());
  // Overlapping marks of the two swarms are painted far to near.
  {
    const auto& ms = both.marks.marks;
    std::vector<size_t> skin, skull;
    for (size_t i = 0; i < ms.size(); ++i) (ms[i].layer == 0 ? skin : skull).push_back(i);
    size_t checked = 0;
    for (size_t i : skin)
      for (size_t j : skull) {
        const auto& p = both.marks.point(ms[i]);
        const auto& q = both.marks.point(ms[j]);
        const float reach = ms[i].size + ms[j].size;
        if (std::abs(p[0] - q[0]) > reach || std::abs(p[1] - q[1]) > reach) continue;
        ++checked;
        if (ms[i].depth != ms[j].depth)
          ASSERT_EQ(i < j, ms[i].depth > ms[j].depth) << "overlapping skin #" << i << " and skull #" << j;
      }
    EXPECT_GT(checked, 100u);
  }

  // The skull without depth test: painted whole over the skin when it draws later...
  r.scene.swarms[1].style.depthTest = false;
  r.scene.swarms[1].style.drawOrder = 5;
  EXPECT_EQ(layersOf(render(r)), (std::vector<std::string>{"skin", "skull"}));
  // ...and under it when it draws first.
  r.scene.swarms[1].style.drawOrder = -1;
  EXPECT_EQ(layersOf(render(r)), (std::vector<std::string>{"skull", "skin"}));
  const Drawing under = render(r);
  const auto skullMarks = test::layerMarks(under, 1);
  ASSERT_FALSE(skullMarks.empty());
  // Painted in the order its visualiser wrote them, not by depth.
  bool sorted = true;
  for (size_t i = 1; i < skullMarks.size(); ++i) sorted = sorted && skullMarks[i - 1].depth >= skullMarks[i].depth;
  EXPECT_FALSE(sorted) << "a swarm without depth test keeps its write order";

  // interleave = false: one layer per swarm, in draw order.
  r.scene.swarms[1].style.depthTest = true;
  r.scene.output.interleave = false;
  EXPECT_EQ(layersOf(render(r)), (std::vector<std::string>{"skull", "skin"}));
  r.scene.swarms[1].style.drawOrder = 1;
  EXPECT_EQ(layersOf(render(r)), (std::vector<std::string>{"skin", "skull"}));
}

TEST(Output, OneLayerPerSwarmUnlessInterleaveIsAskedFor) {
  Scene s = parseSceneText(headScene("interleave = true\n"), "h.toml", "");
  EXPECT_TRUE(s.output.interleave);
  EXPECT_FALSE(parseSceneText(headScene(), "h.toml", "").output.interleave);
}

TEST(Output, SvgLayerIdsAreUniqueForEveryPairOfSwarmNames) {
  // Found by this test (lib/output/svg_writer.cpp, layerId): ids were the name with every
  // character other than a letter or digit turned into '-', plus "-N" for a
  // swarm's N-th run, so distinct swarm names ("a b" and "a-b"; "x" on its
  // second run and a swarm named "x-2") give the same id. The comment above
  // layerId says ids "must be XML names and unique"; duplicate ids make the
  // SVG invalid and Inkscape renames one of the layers.
  Drawing d;
  d.layers = {{"a b"}, {"a-b"}, {"x"}, {"x-2"}};
  for (uint16_t l : {0, 1, 2, 3, 2}) {
    d.marks.dot(10, 10, 1, Colour{}, 0);
    d.marks.marks.back().layer = l;
  }
  const std::string path = test::scratchDir() + "/ids.svg";
  writeSvg(d, path);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file(path.c_str()));
  std::set<std::string> ids;
  for (const auto& l : svgLayers(doc)) EXPECT_TRUE(ids.insert(l.id).second) << "duplicate id \"" << l.id << "\" (" << l.label << ")";
}

// ---------------------------------------------------------------------------
// Byte-identical renders.

class ByteIdentical : public ::testing::TestWithParam<const char*> {};

TEST_P(ByteIdentical, SameSceneSameBytesForAnyThreadCount) {
  const std::string type = GetParam();
  const std::string vis = "type = \"" + type + "\"";
  // Two lights, so StippleScaled and StippleDensity see a range of tones.
  const std::string text = sphereScene(vis, "", true,
                                       "[light]\ndirections = [[0.3, 0.6, 1], [-1, 0, 0.4]]\nweights = [0.8, 0.5]\n");
  const std::string dir = test::scratchDir();
  for (const char* sub : {"/a", "/b", "/c", "/d"}) std::filesystem::create_directories(dir + sub);
  Ran one = runScene(text, 1), two = runScene(text, 2);
  write(one, render(one, 1), dir + "/a");
  write(two, render(two, 2), dir + "/b");
  write(two, render(two, 1), dir + "/c");
  write(one, render(one, 2), dir + "/d");
  const std::string svg = readFileText(dir + "/a/out.svg");
  size_t marks = 0;  // dots ("M x y h0", batched) and other paths
  for (size_t at = svg.find('M'); at != std::string::npos; at = svg.find('M', at + 1)) ++marks;
  EXPECT_GT(marks, 100u) << "the drawing has marks";
  for (const char* f : {"out.svg", "out.pdf", "out.png"}) {
    const std::string a = readFileText(dir + "/a/" + f);
    EXPECT_GT(a.size(), 1000u) << f;
    EXPECT_TRUE(a == readFileText(dir + "/b/" + f)) << type << " " << f << ": 1 and 2 threads differ";
    EXPECT_TRUE(a == readFileText(dir + "/c/" + f)) << type << " " << f << ": a second render differs";
    EXPECT_TRUE(a == readFileText(dir + "/d/" + f)) << type << " " << f << ": render threads change the output";
  }
}

INSTANTIATE_TEST_SUITE_P(Visualisers, ByteIdentical, ::testing::Values("Stipple", "StippleScaled", "StippleDensity", "Dots"));

TEST(Output, WritingTheSameDrawingTwiceGivesTheSameBytes) {
  Ran r = runScene(headScene());
  const Drawing d = render(r);
  const std::string dir = test::scratchDir();
  for (const char* ext : {"svg", "pdf", "png"}) {
    writeDrawing(d, dir + "/1." + ext);
    writeDrawing(d, dir + "/2." + ext);
    EXPECT_TRUE(readFileText(dir + "/1." + ext) == readFileText(dir + "/2." + ext)) << ext;
  }
}

// ---------------------------------------------------------------------------
// [output] options.

namespace {
std::string withoutSize(const std::string& output) {
  return test::replaceOnce(sphereScene("type = \"Dots\""), "width_mm = 50\nheight_mm = 50\n", output);
}
Page presetPage(const std::string& output) {
  return parseSceneText(withoutSize(output), "p.toml", "").output.page();
}
}  // namespace

TEST(Output, PagePresetsAndOrientation) {
  struct Case { const char* text; double w, h; };
  const Case cases[] = {
      {"page = \"A4\"", 210 * kPt, 297 * kPt},
      {"page = \"A4\"\norientation = \"portrait\"", 210 * kPt, 297 * kPt},
      {"page = \"A4\"\norientation = \"landscape\"", 297 * kPt, 210 * kPt},
      {"page = \"A5\"", 148 * kPt, 210 * kPt},
      {"page = \"A5\"\norientation = \"landscape\"", 210 * kPt, 148 * kPt},
      {"page = \"A3\"", 297 * kPt, 420 * kPt},
      {"page = \"A6\"\norientation = \"landscape\"", 148 * kPt, 105 * kPt},
      {"page = \"letter\"", 612, 792},
      {"page = \"letter\"\norientation = \"landscape\"", 792, 612},
      {"page = \"legal\"", 612, 1008},
      {"", 150 * kPt, 150 * kPt},
      {"page = \"custom\"", 150 * kPt, 150 * kPt},
  };
  for (const auto& c : cases) {
    const Page p = presetPage(std::string(c.text) + "\n");
    EXPECT_NEAR(p.width, c.w, 1e-9) << c.text;
    EXPECT_NEAR(p.height, c.h, 1e-9) << c.text;
    EXPECT_DOUBLE_EQ(p.margin, 0.0);
  }
  EXPECT_NEAR(presetPage("page = \"A4\"\norientation = \"landscape\"\n").width, 841.8897637795276, 1e-9);
  EXPECT_NEAR(presetPage("page = \"A4\"\n").width, 595.2755905511812, 1e-9);
  // Custom sizes, margin, dpi and background.
  const Page p = parseSceneText(test::replaceOnce(sphereScene("type = \"Dots\"", "margin_mm = 5\nbackground = \"#ff8000\"\n"),
                                        "dpi = 100", "dpi = 300"),
                                "p.toml", "")
                     .output.page();
  EXPECT_NEAR(p.width, 50 * kPt, 1e-9);
  EXPECT_NEAR(p.margin, 5 * kPt, 1e-9);
  EXPECT_DOUBLE_EQ(p.dpi, 300);
  EXPECT_DOUBLE_EQ(p.background.r, 1.0);
  EXPECT_NEAR(p.background.g, 128 / 255.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.background.a, 1.0);
  const PageBox box = p.printable();
  EXPECT_NEAR(box.x, 5 * kPt, 1e-9);
  EXPECT_NEAR(box.width, 40 * kPt, 1e-9);
  // A rendered A5 landscape page has that size in the drawing and the SVG.
  Ran r = runScene(withoutSize("page = \"A5\"\norientation = \"landscape\"\n"));
  const Drawing d = render(r);
  EXPECT_NEAR(d.width, 210 * kPt, 1e-9);
  EXPECT_NEAR(d.height, 148 * kPt, 1e-9);
  const std::string dir = test::scratchDir();
  write(r, d, dir);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((dir + "/out.svg").c_str()));
  EXPECT_STREQ(doc.child("svg").attribute("width").value(), "595.276pt");
  EXPECT_STREQ(doc.child("svg").attribute("height").value(), "419.528pt");
  const Png png = readPng(dir + "/out.png");
  EXPECT_EQ(png.width, 827) << "210 mm at 100 dpi";
  EXPECT_EQ(png.height, 583);
}

TEST(Output, MarginsMoveTheMarksInsideThePrintableBox) {
  // A page that is not square, so the fit depends on the smaller side.
  const std::string plain = test::replaceOnce(sphereScene("type = \"Dots\"\nradius = 0.8", "", false), "height_mm = 50", "height_mm = 40");
  Ran r0 = runScene(plain);
  Ran r1 = runScene(test::replaceOnce(plain, "dpi = 100", "dpi = 100\nmargin_mm = 8"));
  const Drawing d0 = render(r0), d1 = render(r1);
  const double m = 8 * kPt, W = 50 * kPt, H = 40 * kPt;
  EXPECT_NEAR(d1.clip.x, m, 1e-9);
  EXPECT_NEAR(d1.clip.y, m, 1e-9);
  EXPECT_NEAR(d1.clip.width, W - 2 * m, 1e-9);
  EXPECT_NEAR(d1.clip.height, H - 2 * m, 1e-9);
  EXPECT_NEAR(d0.clip.width, W, 1e-9);
  EXPECT_DOUBLE_EQ(d0.clip.x, 0.0);
  // The same flies, framed in the smaller box: x1 = m + w'/2 + (x0 - W/2)·k.
  ASSERT_EQ(d0.marks.size(), d1.marks.size());
  ASSERT_GT(d0.marks.size(), 200u);
  const double k = (H - 2 * m) / H;
  double minX = 1e9, maxX = -1e9, minY = 1e9, maxY = -1e9;
  for (size_t i = 0; i < d0.marks.size(); ++i) {
    const auto& p0 = d0.marks.point(d0.marks.marks[i]);
    const auto& p1 = d1.marks.point(d1.marks.marks[i]);
    EXPECT_NEAR(p1[0], m + 0.5 * (W - 2 * m) + (p0[0] - 0.5 * W) * k, 2e-3) << i;
    EXPECT_NEAR(p1[1], m + 0.5 * (H - 2 * m) + (p0[1] - 0.5 * H) * k, 2e-3) << i;
    const float rad = d1.marks.marks[i].size;
    minX = std::min(minX, double(p1[0] - rad));
    maxX = std::max(maxX, double(p1[0] + rad));
    minY = std::min(minY, double(p1[1] - rad));
    maxY = std::max(maxY, double(p1[1] + rad));
  }
  EXPECT_GE(minX, m);
  EXPECT_LE(maxX, W - m);
  EXPECT_GE(minY, m);
  EXPECT_LE(maxY, H - m);
  // The SVG clips every layer to the printable box.
  const std::string dir = test::scratchDir();
  write(r1, d1, dir);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((dir + "/out.svg").c_str()));
  const pugi::xml_node rect = doc.child("svg").child("defs").find_child_by_attribute("clipPath", "id", "printable").child("rect");
  ASSERT_TRUE(rect);
  EXPECT_STREQ(rect.attribute("x").value(), "22.677");
  EXPECT_STREQ(rect.attribute("y").value(), "22.677");
  EXPECT_STREQ(rect.attribute("width").value(), "96.378");
  EXPECT_STREQ(rect.attribute("height").value(), "68.031");
  for (const auto& l : svgLayers(doc)) EXPECT_EQ(l.clip, "url(#printable)");
  // Nothing is painted in the PNG's margins.
  const Png png = readPng(dir + "/out.png");
  ASSERT_EQ(png.width, 197);
  ASSERT_EQ(png.height, 157);
  const int mpx = int(std::floor(8 / 25.4 * 100)) - 1;  // 30 pixels (the margin is 31.5)
  size_t inked = 0, marginPixels = 0;
  for (int y = 0; y < png.height; ++y)
    for (int x = 0; x < png.width; ++x) {
      const bool inMargin = x < mpx || y < mpx || x >= png.width - mpx || y >= png.height - mpx;
      const Pixel p = png.at(x, y);
      const bool white = p.a == 255 && p.r == 255 && p.g == 255 && p.b == 255;
      if (inMargin) {
        ++marginPixels;
        EXPECT_TRUE(white) << "ink in the margin at " << x << "," << y;
        if (!white) return;
      } else {
        inked += !white;
      }
    }
  EXPECT_GT(marginPixels, 10000u);
  EXPECT_GT(inked, 500u);
}

TEST(Output, TransparentBackground) {
  Ran r = runScene(sphereScene("type = \"Dots\"\nradius = 2", "background = \"transparent\"", false));
  EXPECT_DOUBLE_EQ(r.scene.output.background.a, 0.0);
  const Drawing d = render(r);
  const std::string dir = test::scratchDir();
  write(r, d, dir);
  const Png png = readPng(dir + "/out.png");
  ASSERT_GT(png.width, 0);
  EXPECT_EQ(png.at(0, 0).a, 0) << "the corner is transparent";
  EXPECT_EQ(png.at(png.width - 1, png.height - 1).a, 0);
  // A dot's centre is opaque ink.
  const auto& p = d.marks.point(d.marks.marks.back());
  const Pixel ink = png.at(int(p[0] * 100 / 72), int(p[1] * 100 / 72));
  EXPECT_EQ(ink.a, 255);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((dir + "/out.svg").c_str()));
  EXPECT_FALSE(doc.child("svg").child("rect")) << "no background rectangle";
  EXPECT_TRUE(doc.child("svg").child("defs").child("clipPath").child("rect")) << "the clip box is still there";

  // "none" is the same; a colour paints the page.
  EXPECT_DOUBLE_EQ(parseSceneText(sphereScene("type = \"Dots\"", "background = \"none\""), "b.toml", "").output.background.a, 0.0);
  Ran red = runScene(sphereScene("type = \"Dots\"\nradius = 2", "background = \"#ff0000\"", false));
  const std::string dir2 = dir + "/red";
  std::filesystem::create_directories(dir2);
  write(red, render(red), dir2);
  const Pixel corner = readPng(dir2 + "/out.png").at(0, 0);
  EXPECT_EQ(corner.a, 255);
  EXPECT_EQ(corner.r, 255);
  EXPECT_EQ(corner.g, 0);
  pugi::xml_document doc2;
  ASSERT_TRUE(doc2.load_file((dir2 + "/out.svg").c_str()));
  const pugi::xml_node bg = doc2.child("svg").child("rect");
  ASSERT_TRUE(bg);
  EXPECT_STREQ(bg.attribute("fill").value(), "#ff0000");
  EXPECT_STREQ(bg.attribute("width").value(), "100%");
  // Half-transparent paper.
  Ran half = runScene(sphereScene("type = \"Dots\"", "background = \"#00ff0080\"", false));
  const std::string dir3 = dir + "/half";
  std::filesystem::create_directories(dir3);
  write(half, render(half), dir3);
  const Pixel hc = readPng(dir3 + "/out.png").at(0, 0);
  EXPECT_NEAR(hc.a, 128, 1);
  EXPECT_NEAR(hc.g, 128, 1) << "premultiplied";
  EXPECT_EQ(hc.r, 0);
  pugi::xml_document doc3;
  ASSERT_TRUE(doc3.load_file((dir3 + "/out.svg").c_str()));
  EXPECT_STREQ(doc3.child("svg").child("rect").attribute("fill-opacity").value(), "0.502");
}

TEST(Output, CopyOfSwarmGetsTheSourcesFliesAndItsOwnVisualiser) {
  const std::string text = sphereScene("type = \"Dots\"\nradius = 0.6", "", false) + R"(
[[swarm]]
name = "copy"
copy_of = "ball"
colour = "#0000ff"
[swarm.visualiser]
type = "Stipple"
size = "1 pt"
[[swarm]]
name = "copy of copy"
copy_of = "copy"
[[swarm.script]]
type = "Freeze"
[swarm.visualiser]
type = "Hide"
)";
  Scene parsed = parseSceneText(text, "c.toml", "");
  ASSERT_EQ(parsed.swarms.size(), 3u);
  EXPECT_EQ(parsed.swarms[0].copyOf, -1);
  EXPECT_EQ(parsed.swarms[1].copyOf, 0);
  EXPECT_EQ(parsed.swarms[2].copyOf, 1);
  EXPECT_TRUE(parsed.swarms[1].script.empty());
  EXPECT_EQ(parsed.swarms[1].visualiserType, "Stipple");
  Ran r = runScene(text);
  const Swarm& src = r.scene.swarms[0].swarm;
  ASSERT_GT(src.size(), 500u);
  for (size_t k = 1; k < 3; ++k) {
    const Swarm& c = r.scene.swarms[k].swarm;
    EXPECT_TRUE(c.position == src.position) << k;
    EXPECT_TRUE(c.normal == src.normal) << k;
    EXPECT_TRUE(c.random == src.random) << k;
    EXPECT_EQ(c.name, r.scene.swarms[k].style.name);
  }
  const Drawing d = render(r);
  ASSERT_EQ(d.layers.size(), 3u);
  EXPECT_EQ(d.layers[1].name, "copy");
  const auto ball = test::layerMarks(d, 0), copy = test::layerMarks(d, 1);
  ASSERT_GT(ball.size(), 200u);
  EXPECT_EQ(copy.size(), ball.size()) << "the same front-facing flies";
  for (const Mark& m : ball) EXPECT_FLOAT_EQ(m.size, 0.6f);
  for (const Mark& m : copy) {
    EXPECT_FLOAT_EQ(m.size, 1.0f) << "drawn by its own visualiser";
    EXPECT_DOUBLE_EQ(m.colour.b, 1.0) << "in its own colour (blue, faded towards the white page)";
    EXPECT_NEAR(m.colour.r, m.colour.g, 1e-12);
  }
  EXPECT_TRUE(test::layerMarks(d, 2).empty()) << "Hide";
}

TEST(Output, AFilteringCopyOfAFilteringSwarmSeesWhatItsSourceSees) {
  // Found by this test (view/visibility + copy_of): a copy has exactly its source's
  // flies, so when both filter in the same (common) group their cones
  // coincide in the shared ID buffer, the source wins every tie, and the copy
  // is hidden entirely: on this sphere the source draws 1257 dots and the
  // copy 0. A copy meant to draw the same surface a second way (thesis B.1
  // "x2", e.g. stipples plus another visualiser) shows nothing unless its
  // filter is off (then it is not occluded at all) or it is put in a group
  // of its own (then nothing else hides it).
  const std::string base = sphereScene("type = \"Dots\"", "", true);
  Ran r = runScene(base + R"(
[[swarm]]
name = "copy"
copy_of = "ball"
filter = true
[swarm.visualiser]
type = "Dots"
radius = 1
)");
  const Drawing d = render(r);
  const size_t ball = test::layerMarks(d, 0).size(), copy = test::layerMarks(d, 1).size();
  ASSERT_GT(ball, 500u);
  EXPECT_EQ(copy, ball) << "the copy sees " << copy << " of the " << ball << " flies its source sees";
}

// ---------------------------------------------------------------------------
// Invalid input: BadInput naming the file and line.

TEST(Output, BadOptionsNameTheFileAndLine) {
  const std::string base = sphereScene("type = \"Stipple\"\nsize = \"0.3 mm\"");
  auto expectBad = [&](const std::string& text, const std::string& needle, std::vector<std::string> fragments) {
    fragments.push_back(lineOf("bad.toml", text, needle));
    test::expectBadInput([&] { parseSceneText(text, "bad.toml", ""); }, fragments);
  };
  // Colours.
  std::string t = test::replaceOnce(base, "colour = \"#804020\"", "colour = \"#80402\"");
  expectBad(t, "colour =", {"swarm \"ball\"", "'colour' must be \"#rrggbb\"", "#80402"});
  t = test::replaceOnce(base, "dpi = 100", "dpi = 100\nbackground = \"blurple\"");
  expectBad(t, "background", {"[output]", "'background'", "blurple"});
  // Sizes.
  t = test::replaceOnce(base, "size = \"0.3 mm\"", "size = \"0.3 furlong\"");
  expectBad(t, "size = \"0.3", {"swarm \"ball\" visualiser (Stipple)", "'size' must be a size", "0.3 furlong"});
  t = test::replaceOnce(base, "size = \"0.3 mm\"", "size = -1");
  expectBad(t, "size = -1", {"visualiser (Stipple)", "'size' must be positive"});
  t = test::replaceOnce(base, "type = \"Stipple\"\nsize = \"0.3 mm\"", "type = \"StippleScaled\"\nmax_size = \"2 cubits\"");
  expectBad(t, "max_size", {"visualiser (StippleScaled)", "'max_size' must be a size"});
  // Pages.
  t = test::replaceOnce(base, "width_mm = 50\nheight_mm = 50\n", "page = \"A9\"\n");
  expectBad(t, "page =", {"[output]", "unknown page 'A9'", "A4"});
  t = test::replaceOnce(base, "width_mm = 50", "page = \"A4\"\nwidth_mm = 50");
  expectBad(t, "page =", {"[output]", "either 'page' or 'width_mm'/'height_mm'"});
  t = test::replaceOnce(base, "width_mm = 50\nheight_mm = 50\n", "height_mm = 50\npage = \"A4\"\n");
  expectBad(t, "page =", {"either 'page' or 'width_mm'/'height_mm'"});
  t = test::replaceOnce(base, "width_mm = 50\nheight_mm = 50\n", "page = \"A4\"\norientation = \"sideways\"\n");
  expectBad(t, "orientation", {"[output]", "'orientation' must be \"portrait\" or \"landscape\""});
  t = test::replaceOnce(base, "dpi = 100", "dpi = 100\norientation = \"landscape\"");
  expectBad(t, "orientation", {"'orientation' applies to page presets"});
  // Margins: 50 mm leaves 5 mm inside only up to 22.5 mm.
  t = test::replaceOnce(base, "dpi = 100", "dpi = 100\nmargin_mm = 23");
  expectBad(t, "margin_mm", {"[output]", "'margin_mm' must be at least 0 and leave 5 mm"});
  t = test::replaceOnce(base, "dpi = 100", "dpi = 100\nmargin_mm = -1");
  expectBad(t, "margin_mm", {"'margin_mm'"});
  EXPECT_NO_THROW(parseSceneText(test::replaceOnce(base, "dpi = 100", "dpi = 100\nmargin_mm = 22.5"), "ok.toml", ""));
  // Lights.
  const std::string lit = test::replaceOnce(base, "dpi = 100", "dpi = 100\n[light]\nLIGHT");
  expectBad(test::replaceOnce(lit, "LIGHT", "directions = [0, 0, 0]"), "directions", {"[light]", "non-zero finite vector"});
  expectBad(test::replaceOnce(lit, "LIGHT", "directions = [1, 2]"), "directions", {"[light]", "'directions' must be [x, y, z]"});
  expectBad(test::replaceOnce(lit, "LIGHT", "directions = [[1, 0, 0], [0, 1]]"), "directions", {"'directions' must be [x, y, z]"});
  expectBad(test::replaceOnce(lit, "LIGHT", "directions = []"), "directions", {"'directions'"});
  expectBad(test::replaceOnce(lit, "LIGHT", "directions = [1, 0, \"up\"]"), "directions", {"'directions' entries must be numbers"});
  expectBad(test::replaceOnce(lit, "LIGHT", "directions = [[1, 0, 0], [0, 1, 0]]\nweights = [1]"), "weights",
            {"[light]", "'weights' must list one number per light direction"});
  expectBad(test::replaceOnce(lit, "LIGHT", "weights = [1]"), "weights", {"'weights' must list one number per light direction"});
  expectBad(test::replaceOnce(lit, "LIGHT", "directions = [1, 0, 0]\nweights = [-0.5]"), "weights", {"'weights' must be numbers in 0..16"});
  expectBad(test::replaceOnce(lit, "LIGHT", "space = \"eye\""), "space", {"[light]", "'space' must be \"camera\" or \"world\"", "eye"});
  expectBad(test::replaceOnce(lit, "LIGHT", "sided = \"both\""), "sided", {"[light]", "'sided' must be \"one\" or \"two\"", "both"});
  expectBad(test::replaceOnce(lit, "LIGHT", "direction = [1, 0, 0]"), "direction =", {"[light]", "unknown key 'direction'", "directions"});
  // copy_of and names.
  const std::string two = base + R"(
[[swarm]]
name = "second"
[swarm.visualiser]
type = "Dots"
)";
  expectBad(test::replaceOnce(two, "name = \"second\"", "name = \"second\"\ncopy_of = \"ghost\""), "copy_of",
            {"swarm \"second\"", "'copy_of' names no earlier swarm", "ghost"});
  t = test::replaceOnce(two, "filter = true", "filter = true\ncopy_of = \"second\"");
  expectBad(t, "copy_of", {"swarm \"ball\"", "'copy_of' names no earlier swarm", "\"second\"", "after its source"});
  expectBad(test::replaceOnce(two, "name = \"second\"", "name = \"second\"\ncopy_of = \"second\""), "copy_of",
            {"'copy_of' names no earlier swarm"});
  expectBad(test::replaceOnce(two, "name = \"second\"", "name = \"ball\"\ncopy_of = \"ball\""), "name = \"ball\"\ncopy_of",
            {"two swarms are named \"ball\""});
  expectBad(test::replaceOnce(two, "name = \"second\"\n", "name = \"ball\"\n[[swarm.script]]\ntype = \"Freeze\"\n"),
            "name = \"ball\"\n[[swarm.script]]", {"two swarms are named \"ball\"", "unique"});
  expectBad(test::replaceOnce(two, "name = \"second\"", "name = \"second\"\ncopy_of = 3"), "copy_of", {"'copy_of' must be a string"});
  // Visualiser keys.
  expectBad(test::replaceOnce(base, "size = \"0.3 mm\"", "sise = \"0.3 mm\""), "sise", {"visualiser (Stipple)", "unknown key 'sise'", "size"});
  expectBad(test::replaceOnce(base, "type = \"Stipple\"\nsize = \"0.3 mm\"", "type = \"StippleDensity\"\nthreshhold = 0.5"), "threshhold",
            {"visualiser (StippleDensity)", "unknown key 'threshhold'", "threshold"});
  expectBad(test::replaceOnce(base, "type = \"Stipple\"", "type = \"Stiple\""), "type = \"Stiple\"", {"unknown visualiser 'Stiple'", "Stipple"});
  expectBad(test::replaceOnce(base, "type = \"Stipple\"\nsize = \"0.3 mm\"", "type = \"Stipple\"\nshade = \"flat\""), "shade",
            {"'shade' must be \"ink\" or \"diffuse\""});
  // The output's unknown keys too.
  expectBad(test::replaceOnce(base, "dpi = 100", "dpi = 100\nmargin = 5"), "margin =", {"[output]", "unknown key 'margin'", "margin_mm"});
}

TEST(Output, ValidLightSettingsParse) {
  const std::string base = sphereScene("type = \"Dots\"");
  auto lightOf = [&](const std::string& light) {
    return parseSceneText(test::replaceOnce(base, "dpi = 100", "dpi = 100\n[light]\n" + light), "l.toml", "").light;
  };
  LightSettings l = lightOf("directions = [0, 0, 2]");
  ASSERT_EQ(l.directions.size(), 1u);
  EXPECT_NEAR((l.directions[0] - Vec3d(0, 0, 1)).length(), 0.0, 1e-12) << "normalised";
  EXPECT_TRUE(l.inCamera);
  EXPECT_FALSE(l.twoSided);
  EXPECT_TRUE(l.weights.empty());
  l = lightOf("directions = [[1, 0, 0], [0, 3, 4]]\nweights = [0.25, 2]\nspace = \"world\"\nsided = \"two\"");
  ASSERT_EQ(l.directions.size(), 2u);
  EXPECT_NEAR((l.directions[1] - Vec3d(0, 0.6, 0.8)).length(), 0.0, 1e-12);
  EXPECT_EQ(l.weights, (std::vector<double>{0.25, 2}));
  EXPECT_FALSE(l.inCamera);
  EXPECT_TRUE(l.twoSided);
  l = parseSceneText(base, "l.toml", "").light;
  EXPECT_TRUE(l.directions.empty()) << "no [light]: one light at the eye";
  // The view resolves them.
  Ran r = runScene(test::replaceOnce(sphereScene("type = \"Dots\"", "", false), "dpi = 100", "dpi = 100\n[light]\ndirections = [1, 0, 0]"));
  const View v = sceneViews(r.scene, r.volumes).front();
  ASSERT_EQ(v.light.sources.size(), 1u);
  EXPECT_FALSE(v.light.sources[0].atEye);
  EXPECT_NEAR((v.light.sources[0].direction - v.camera.right()).length(), 0.0, 1e-12);
}

// ---------------------------------------------------------------- orientation
// issue 10 §4: `convert` must keep the patient frame. A marker volume (an
// asymmetric blob) in a RAS NIfTI and a RAS NRRD, read directly and after
// conversion to .vdb, puts the marker at the same LPS position and renders
// the same picture.
namespace {

constexpr int kMx = 12, kMy = 10, kMz = 8;

std::vector<uint8_t> markerVoxels() {
  std::vector<uint8_t> v(size_t(kMx * kMy * kMz), 0);
  for (int z = 4; z <= 6; ++z)
    for (int y = 6; y <= 8; ++y)
      for (int x = 1; x <= 3; ++x) v[size_t((z * kMy + y) * kMx + x)] = 200;
  return v;
}

std::string writeMarkerNifti(const std::string& dir) {
  std::vector<uint8_t> b(352, 0);
  auto put = [&](size_t at, auto value) { std::memcpy(&b[at], &value, sizeof value); };
  put(0, int32_t(348));
  const int16_t dim[8] = {3, kMx, kMy, kMz, 1, 1, 1, 1};
  for (int i = 0; i < 8; ++i) put(40 + 2 * size_t(i), dim[i]);
  put(70, int16_t(2));  // DT_UINT8
  put(72, int16_t(8));
  const float pixdim[8] = {1, 2, 2, 2, 1, 1, 1, 1};
  for (int i = 0; i < 8; ++i) put(76 + 4 * size_t(i), pixdim[i]);
  put(108, 352.0f);
  put(254, int16_t(1));  // sform_code: scanner (RAS)
  const float srow[3][4] = {{2, 0, 0, -10}, {0, 2, 0, 5}, {0, 0, 2, 3}};
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 4; ++c) put(280 + 16 * size_t(r) + 4 * size_t(c), srow[r][c]);
  std::memcpy(&b[344], "n+1\0", 4);
  const auto voxels = markerVoxels();
  b.insert(b.end(), voxels.begin(), voxels.end());
  const std::string path = dir + "/marker.nii";
  test::writeBytes(path, b.data(), b.size());
  return path;
}

std::string writeMarkerNrrd(const std::string& dir) {
  const std::string header =
      "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 12 10 8\nspace: right-anterior-superior\n"
      "space directions: (2,0,0) (0,2,0) (0,0,2)\nspace origin: (-10,5,3)\nencoding: raw\n\n";
  const auto voxels = markerVoxels();
  const std::string path = dir + "/marker.nrrd";
  test::writeText(path, header);
  test::appendBytes(path, voxels.data(), voxels.size());
  return path;
}

// LPS position of the marker's centre voxel (2, 7, 5).
openvdb::math::Vec3d markerLps(const VoxelData& v) {
  const openvdb::math::Vec3d ijk(2, 7, 5);
  openvdb::math::Vec3d w = v.origin;
  for (int a = 0; a < 3; ++a)
    for (int r = 0; r < 3; ++r) w[r] += v.direction[r][a] * v.spacing[a] * ijk[a];
  return spaceToLps(v.space) * w;
}

std::string markerScene(const std::string& file) {
  return "[volume]\nfile = \"" + file + "\"\n[camera]\nazimuth = 30\nelevation = 10\n[output]\nfiles = [\"a.svg\"]\n"
         "[[swarm]]\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 100\nstep = 0.02\n"
         "[swarm.visualiser]\ntype = \"Dots\"\n";
}

}  // namespace

TEST(Orientation, ConvertKeepsThePatientFrameOfRasFiles) {
  const std::string dir = test::scratchDir();
  for (const std::string& in : {writeMarkerNifti(dir), writeMarkerNrrd(dir)}) {
    SCOPED_TRACE(in);
    const VoxelData original = loadVoxelData(in);
    ASSERT_EQ(original.space, "RAS");
    // The marker sits at x = -10 + 2·2 = -6 mm RAS, i.e. 6 mm to the left.
    const auto lps = markerLps(original);
    EXPECT_NEAR(lps[0], 6.0, 1e-9);
    EXPECT_NEAR(lps[1], -(5.0 + 14.0), 1e-9);
    EXPECT_NEAR(lps[2], 13.0, 1e-9);
    const std::string out = dir + "/converted.vdb";
    writeVdb(original, out);
    const VoxelData converted = loadVoxelData(out);
    EXPECT_EQ(converted.space, "LPS");
    const auto back = markerLps(converted);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(back[a], lps[a], 1e-6) << "axis " << a;
    const Volume va(loadVoxelData(in)), vb(loadVoxelData(out));
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) EXPECT_NEAR(va.patientRotation()[r][c], vb.patientRotation()[r][c], 1e-9);
    // The same picture from either file.
    Ran a = test::runSceneText(markerScene(in));
    Ran b = test::runSceneText(markerScene(out));
    const Drawing da = renderView(*a.session, a.scene, a.volumes, sceneViews(a.scene, a.volumes).front(), 2);
    const Drawing db = renderView(*b.session, b.scene, b.volumes, sceneViews(b.scene, b.volumes).front(), 2);
    ASSERT_GT(da.dotCount(), 10u);
    ASSERT_EQ(da.marks.points.size(), db.marks.points.size());
    for (size_t i = 0; i < da.marks.points.size(); ++i) {
      EXPECT_NEAR(da.marks.points[i][0], db.marks.points[i][0], 1e-4) << i;
      EXPECT_NEAR(da.marks.points[i][1], db.marks.points[i][1], 1e-4) << i;
    }
  }
}
