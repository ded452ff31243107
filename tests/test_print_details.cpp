// Print details (issue 33 §3): a 5 mm margin by default when a scene has
// annotations (0 without, any value when set), the PNG's dpi in a pHYs
// chunk, the PDF page's TrimBox (= MediaBox), and [output] grey = true
// writing every colour as its luminance in every format.
#include <gtest/gtest.h>
#include <cairo.h>
#include <zlib.h>

#include <pugixml.hpp>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/error.h"
#include "output/writer.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

constexpr double kPt = 72.0 / 25.4;

// The sphere phantom in an orange-brown ink on a cream page; `output` goes
// on in [output], `tail` after the swarm (e.g. an [annotations] table).
std::string scene(const std::string& output, const std::string& tail = "") {
  return "seed = 2\n[volume]\nphantom = \"sphere\"\nsize = 32\n[camera]\nazimuth = 20\nelevation = 15\n"
         "[output]\nfiles = [\"p.svg\", \"p.pdf\", \"p.png\"]\nwidth_mm = 40\nheight_mm = 40\ndpi = 100\n"
         "background = \"#fff0d0\"\n" + output +
         "\n[[swarm]]\nname = \"ball\"\ncolour = \"#c04010\"\nfilter = true\n[[swarm.script]]\n"
         "type = \"InitIsoBruteforce\"\niso = \"50%\"\nstep = 0.04\n[swarm.visualiser]\ntype = \"Stipple\"\n" + tail;
}

double marginMm(const std::string& text) { return parseSceneText(text, "m.toml", "").output.page().margin / kPt; }

struct Rendered {
  test::RanScene ran;
  Drawing drawing;
  std::string dir;
};

void renderAndWrite(const std::string& text, Rendered& r) {
  r.ran = test::runSceneText(text, 2, Backend::Reference, "p.toml");
  r.drawing = renderView(*r.ran.session, r.ran.scene, r.ran.volumes, sceneViews(r.ran.scene, r.ran.volumes).front(), 2);
  r.dir = test::scratchDir();
  RunOptions opt;
  opt.outDir = r.dir;
  writeOutputs(*r.ran.session, r.ran.scene, r.drawing, opt);
}

uint32_t big32(const std::string& s, size_t at) {
  return uint32_t(uint8_t(s[at])) << 24 | uint32_t(uint8_t(s[at + 1])) << 16 | uint32_t(uint8_t(s[at + 2])) << 8 |
         uint32_t(uint8_t(s[at + 3]));
}

struct Chunk {
  std::string type, data;
  bool crcOk = false;
};

std::vector<Chunk> pngChunks(const std::string& png) {
  std::vector<Chunk> out;
  EXPECT_EQ(png.compare(0, 8, "\x89PNG\r\n\x1a\n", 8), 0) << "PNG signature";
  for (size_t at = 8; at + 12 <= png.size();) {
    const uint32_t len = big32(png, at);
    if (at + 12 + len > png.size()) {
      ADD_FAILURE() << "chunk runs past the end";
      break;
    }
    Chunk c{png.substr(at + 4, 4), png.substr(at + 8, len)};
    const uLong crc = crc32(crc32(0L, Z_NULL, 0), reinterpret_cast<const Bytef*>(png.data() + at + 4), uInt(len + 4));
    c.crcOk = crc == big32(png, at + 8 + len);
    out.push_back(c);
    at += 12 + len;
  }
  return out;
}

bool isGreyHex(const std::string& v) {
  if (v == "none" || v.empty()) return true;
  if (v.size() != 7 || v[0] != '#') return false;
  return v.substr(1, 2) == v.substr(3, 2) && v.substr(3, 2) == v.substr(5, 2);
}

// Every fill and stroke in the SVG: {grey ones, coloured ones}.
void countPaints(const pugi::xml_node& n, int& grey, int& coloured) {
  for (const char* what : {"fill", "stroke"}) {
    const pugi::xml_attribute a = n.attribute(what);
    if (!a) continue;
    (isGreyHex(a.value()) ? grey : coloured) += 1;
  }
  for (const auto& c : n.children()) countPaints(c, grey, coloured);
}

// {grey pixels, coloured pixels} of a PNG read by Cairo (premultiplied
// ARGB: a grey stays r = g = b there too).
void countPixels(const std::string& path, long& grey, long& coloured) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(path.c_str());
  ASSERT_EQ(cairo_surface_status(s), CAIRO_STATUS_SUCCESS) << path;
  cairo_surface_flush(s);
  const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s);
  const int stride = cairo_image_surface_get_stride(s);
  const unsigned char* data = cairo_image_surface_get_data(s);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint32_t p = reinterpret_cast<const uint32_t*>(data + size_t(y) * stride)[x];
      const uint32_t r = (p >> 16) & 255, g = (p >> 8) & 255, b = p & 255;
      (r == g && g == b ? grey : coloured) += 1;
    }
  cairo_surface_destroy(s);
}

std::string errorOf(const std::string& text) {
  try {
    parseSceneText(text, "bad.toml", "");
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST(PrintDetails, MarginIsFiveMillimetresWithAnnotationsZeroWithoutUnlessSet) {
  EXPECT_DOUBLE_EQ(marginMm(scene("")), 0.0) << "no annotations: the drawing may fill the page";
  EXPECT_NEAR(marginMm(scene("", "[annotations]\nscale_bar = true\n")), 5.0, 1e-9);
  EXPECT_NEAR(marginMm(scene("", "[annotations]\nlegend = true\n")), 5.0, 1e-9);
  EXPECT_NEAR(marginMm(scene("", "[[annotations.label]]\ntext = \"x\"\nat = [0, 0, 0]\n")), 5.0, 1e-9);
  // Set explicitly: whatever the scene says, 0 included (bleed when asked).
  EXPECT_DOUBLE_EQ(marginMm(scene("margin_mm = 0\n", "[annotations]\nscale_bar = true\n")), 0.0);
  EXPECT_NEAR(marginMm(scene("margin_mm = 2\n", "[annotations]\nscale_bar = true\n")), 2.0, 1e-9);
  EXPECT_NEAR(marginMm(scene("margin_mm = 3\n")), 3.0, 1e-9);
  // A page too small for 5 mm keeps 5 mm inside the margins.
  std::string tiny = test::replaceOnce(test::replaceOnce(scene("", "[annotations]\nscale_bar = true\n"),
                                                         "width_mm = 40", "width_mm = 10"),
                                       "height_mm = 40", "height_mm = 10");
  EXPECT_NEAR(marginMm(tiny), 2.5, 1e-9);
}

TEST(PrintDetails, PngRecordsItsDpiInPhysAndPdfHasATrimBox) {
  Rendered r;
  renderAndWrite(scene(""), r);
  const std::string png = test::readText(r.dir + "/p.png");
  const std::vector<Chunk> chunks = pngChunks(png);
  ASSERT_GE(chunks.size(), 4u);
  EXPECT_EQ(chunks[0].type, "IHDR");
  ASSERT_EQ(chunks[1].type, "pHYs") << "right after IHDR";
  for (const Chunk& c : chunks) EXPECT_TRUE(c.crcOk) << c.type;
  EXPECT_EQ(chunks.back().type, "IEND");
  ASSERT_EQ(chunks[1].data.size(), 9u);
  const uint32_t want = uint32_t(std::lround(100 / 0.0254));  // 3937
  EXPECT_EQ(big32(chunks[1].data, 0), want);
  EXPECT_EQ(big32(chunks[1].data, 4), want);
  EXPECT_EQ(int(uint8_t(chunks[1].data[8])), 1) << "unit: metre";
  int phys = 0;
  for (const Chunk& c : chunks) phys += c.type == "pHYs";
  EXPECT_EQ(phys, 1);
  // Other dpi, in memory; the same drawing gives the same bytes.
  WriteOptions wo;
  wo.pngDpi = 300;
  const std::string png300 = pngBytes(r.drawing, wo, "mem");
  const std::vector<Chunk> c300 = pngChunks(png300);
  ASSERT_GE(c300.size(), 2u);
  ASSERT_EQ(c300[1].type, "pHYs");
  EXPECT_EQ(big32(c300[1].data, 0), 11811u);
  EXPECT_EQ(png300, pngBytes(r.drawing, wo, "mem"));
  // Cairo still reads it, at the same size.
  cairo_surface_t* s = cairo_image_surface_create_from_png((r.dir + "/p.png").c_str());
  EXPECT_EQ(cairo_surface_status(s), CAIRO_STATUS_SUCCESS);
  EXPECT_EQ(cairo_image_surface_get_width(s), int(std::lround(40 / 25.4 * 100)));
  cairo_surface_destroy(s);

  // The PDF: a TrimBox equal to the MediaBox, and a cross-reference table
  // whose every offset still lands on its object.
  const std::string pdf = test::readText(r.dir + "/p.pdf");
  EXPECT_EQ(pdf, pdfBytes(r.drawing, "mem"));
  const size_t mb = pdf.find("/MediaBox [");
  const size_t tb = pdf.find("/TrimBox [");
  ASSERT_NE(mb, std::string::npos);
  ASSERT_NE(tb, std::string::npos) << "TrimBox";
  EXPECT_EQ(pdf.find("/TrimBox [", tb + 1), std::string::npos) << "one page, one TrimBox";
  const std::string media = pdf.substr(mb + 10, pdf.find(']', mb) - mb - 9);
  const std::string trim = pdf.substr(tb + 9, pdf.find(']', tb) - tb - 8);
  EXPECT_EQ(trim, media);
  double x0, y0, w, h;
  ASSERT_EQ(std::sscanf(trim.c_str(), "[ %lf %lf %lf %lf ]", &x0, &y0, &w, &h), 4) << trim;
  EXPECT_EQ(x0, 0);
  EXPECT_EQ(y0, 0);
  EXPECT_NEAR(w, 40 * kPt, 1e-3);
  EXPECT_NEAR(h, 40 * kPt, 1e-3);
  const size_t sx = pdf.rfind("startxref");
  ASSERT_NE(sx, std::string::npos);
  const size_t xref = std::strtoul(pdf.c_str() + sx + 10, nullptr, 10);
  ASSERT_EQ(pdf.compare(xref, 4, "xref"), 0) << "startxref points at the table";
  unsigned first = 0, count = 0;
  ASSERT_EQ(std::sscanf(pdf.c_str() + xref + 4, " %u %u", &first, &count), 2);
  size_t at = pdf.find('\n', xref + 5) + 1;
  int checked = 0;
  for (unsigned k = 0; k < count; ++k, at += 20) {
    if (pdf[at + 17] != 'n') continue;
    const size_t off = std::strtoul(pdf.substr(at, 10).c_str(), nullptr, 10);
    const std::string head = std::to_string(first + k) + " 0 obj";
    EXPECT_EQ(pdf.compare(off, head.size(), head), 0) << "object " << first + k << " at " << off;
    ++checked;
  }
  EXPECT_GT(checked, 5);
}

TEST(PrintDetails, GreyWritesOnlyGreyInksInEveryFormat) {
  EXPECT_FALSE(parseSceneText(scene(""), "p.toml", "").output.grey);
  // The luminance: Rec. 709 weights on linear light, back to sRGB.
  const Colour red = greyOf({1, 0, 0, 0.5});
  EXPECT_NEAR(red.r, 1.055 * std::pow(0.2126, 1 / 2.4) - 0.055, 1e-12);
  EXPECT_EQ(red.r, red.g);
  EXPECT_EQ(red.g, red.b);
  EXPECT_EQ(red.a, 0.5) << "alpha kept";
  EXPECT_EQ(greyOf({0.3, 0.3, 0.3, 1}).r, 0.3) << "a grey stays itself";
  EXPECT_EQ(greyOf({1, 1, 1, 1}).r, 1.0);

  // Without grey the SVG and PNG have colour (the check can fail) ...
  Rendered colour;
  renderAndWrite(scene("", "[annotations]\nlegend = true\nscale_bar = true\n"), colour);
  pugi::xml_document doc;
  ASSERT_TRUE(doc.load_file((colour.dir + "/p.svg").c_str()));
  int grey = 0, coloured = 0;
  countPaints(doc, grey, coloured);
  EXPECT_GT(coloured, 0);
  long gp = 0, cp = 0;
  countPixels(colour.dir + "/p.png", gp, cp);
  EXPECT_GT(cp, 0);

  // ... with it, none: marks, legend swatches, text and page.
  Rendered g;
  renderAndWrite(scene("grey = true\nplotter = true\n", "[annotations]\nlegend = true\nscale_bar = true\n"), g);
  ASSERT_TRUE(doc.load_file((g.dir + "/p.svg").c_str()));
  grey = coloured = 0;
  countPaints(doc, grey, coloured);
  std::printf("grey SVG: %d grey paints, %d coloured\n", grey, coloured);
  EXPECT_GT(grey, 3);
  EXPECT_EQ(coloured, 0);
  ASSERT_TRUE(doc.load_file((g.dir + "/p.plot.svg").c_str())) << "the plotter file";
  grey = coloured = 0;
  countPaints(doc, grey, coloured);
  EXPECT_GT(grey, 0);
  EXPECT_EQ(coloured, 0) << "the plotter's pens are grey too";
  gp = cp = 0;
  countPixels(g.dir + "/p.png", gp, cp);
  std::printf("grey PNG: %ld grey pixels, %ld coloured\n", gp, cp);
  EXPECT_EQ(cp, 0);
  EXPECT_GT(gp, 0);
  EXPECT_EQ(g.drawing.marks.size(), colour.drawing.marks.size()) << "the same marks, only their colours differ";
  // The PDF's colour operators: its content is deflated, so check the
  // drawing it is painted from instead (one paint path for all formats).
  for (const Mark& m : g.drawing.marks.marks) EXPECT_TRUE(m.colour.r == m.colour.g && m.colour.g == m.colour.b);
  EXPECT_EQ(g.drawing.background.r, g.drawing.background.b);
}

TEST(PrintDetails, BadGreyIsAOneLineErrorNamingTheKey) {
  for (const char* bad : {"grey = \"yes\"\n", "grey = 1\n"}) {
    const std::string e = errorOf(scene(bad));
    EXPECT_NE(e.find("'grey'"), std::string::npos) << e;
    EXPECT_NE(e.find("bad.toml"), std::string::npos) << e;
    EXPECT_EQ(e.find('\n'), std::string::npos) << e;
  }
}
