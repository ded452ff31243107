// The print floor (issue 22 §3): no dot is drawn smaller across than
// [output] min_dot_mm and no line thinner than min_line_mm; stipples keep
// their tone with fewer dots of the floor's size, so a figure printed small
// keeps the large page's mean ink in our PNG; poppler's rendering of the
// PDF, which widens dots of a pixel or less, comes far nearer to it too.
#include <gtest/gtest.h>

#include <cairo.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "output/writer.h"
#include "scene/runner.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

std::string scene(double pageMm, const std::string& extra) {
  return "seed = 1\n[volume]\nphantom = \"head\"\nsize = 64\n[camera]\nazimuth = 35\nelevation = 15\nzoom = 1.4\n"
         "[output]\nfiles = [\"f.png\", \"f.pdf\"]\nwidth_mm = " + std::to_string(pageMm) + "\nheight_mm = " +
         std::to_string(pageMm) + "\ndpi = 300\n" + extra +
         "\n[[swarm]]\nname = \"bone\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = \"78%\"\nstep = 0.008\n"
         "[swarm.visualiser]\ntype = \"StippleScaled\"\nmax_size = \"1 spacing\"\n"
         "[[swarm]]\nname = \"skin\"\nfilter = false\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = \"16%\"\n"
         "step = 0.008\n[swarm.visualiser]\ntype = \"StippleDensity\"\nsize = \"0.3 spacing\"\npower = 2\n";
}

// Mean ink (1 − mean luminance over white) of a PNG, read by Cairo.
double meanInk(const std::string& png) {
  cairo_surface_t* s = cairo_image_surface_create_from_png(png.c_str());
  EXPECT_EQ(cairo_surface_status(s), CAIRO_STATUS_SUCCESS) << png;
  const int w = cairo_image_surface_get_width(s), h = cairo_image_surface_get_height(s),
            stride = cairo_image_surface_get_stride(s);
  const bool alpha = cairo_image_surface_get_format(s) == CAIRO_FORMAT_ARGB32;
  const unsigned char* data = cairo_image_surface_get_data(s);
  double ink = 0;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x) {
      const uint32_t px = *reinterpret_cast<const uint32_t*>(data + y * stride + 4 * x);
      const double a = alpha ? ((px >> 24) & 255) / 255.0 : 1.0;
      // Premultiplied: over white paper, luminance = colour + (1 − a).
      const double r = ((px >> 16) & 255) / 255.0 + (1 - a), g = ((px >> 8) & 255) / 255.0 + (1 - a),
                   b = (px & 255) / 255.0 + (1 - a);
      ink += 1.0 - (0.2126 * r + 0.7152 * g + 0.0722 * b);
    }
  cairo_surface_destroy(s);
  return ink / (double(w) * h);
}

struct Inks {
  double png = 0, poppler = -1;  // -1: pdftoppm absent
  float smallestDot = 1e9f;
};

Inks render(double pageMm, const std::string& extra) {
  test::RanScene r = test::runSceneText(scene(pageMm, extra), 2, Backend::Reference, "floor.toml");
  const View view = sceneViews(r.scene, r.volumes).front();
  const Drawing d = renderView(*r.session, r.scene, r.volumes, view, 2);
  const std::string dir = test::scratchDir();
  writeDrawing(d, dir + "/f.png", WriteOptions{300.0, {}});
  writeDrawing(d, dir + "/f.pdf");
  Inks out;
  out.png = meanInk(dir + "/f.png");
  for (const auto& m : d.marks.marks) out.smallestDot = std::min(out.smallestDot, 2 * m.size);
  if (std::system("command -v pdftoppm >/dev/null 2>&1") == 0 &&
      std::system(("pdftoppm -r 300 -png -singlefile " + dir + "/f.pdf " + dir + "/poppler").c_str()) == 0)
    out.poppler = meanInk(dir + "/poppler.png");
  return out;
}

}  // namespace

TEST(PrintFloor, ASmallPageKeepsTheLargePagesInk) {
  // 100 mm and 12 mm pages: on the small one most dots would be finer
  // than a 1200 dpi press holds (0.08 mm).
  const Inks large = render(100, ""), small = render(12, ""), bare = render(12, "min_dot_mm = 0\n");
  std::printf("mean ink: 100 mm page %.4f (poppler %.4f); 12 mm page %.4f (poppler %.4f), without the floor %.4f "
              "(poppler %.4f); smallest dot %.3f pt (floor 0.227 pt), %.3f pt without\n",
              large.png, large.poppler, small.png, small.poppler, bare.png, bare.poppler, small.smallestDot,
              bare.smallestDot);
  EXPECT_NEAR(small.png / large.png, 1.0, 0.10);
  EXPECT_GE(small.smallestDot, float(0.08 * 72 / 25.4) - 1e-4f);
  EXPECT_LT(bare.smallestDot, float(0.08 * 72 / 25.4)) << "the test page must need the floor";
  if (small.poppler < 0) {
    std::printf("pdftoppm not installed (Debian poppler-utils): poppler's rendering not checked\n");
    return;
  }
  // Poppler's Splash rasteriser widens dots of about a pixel (the floor is
  // 0.94 px at 300 dpi): with the floor it stays far nearer the large
  // page's ink than without, where it widens every sub-pixel dot.
  EXPECT_LT(std::abs(small.poppler / large.poppler - 1), 0.5 * std::abs(bare.poppler / large.poppler - 1));
}

TEST(PrintFloor, NoLineIsThinnerThanTheFloor) {
  const std::string text = "seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 48\n[output]\nfiles = [\"s.svg\"]\n"
                           "min_line_mm = 0.2\n[[swarm]]\nname = \"ball\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\n"
                           "iso = 127.5\nstep = 0.02\n[swarm.visualiser]\ntype = \"SilhouetteFollow\"\nwidth = \"0.1 pt\"\n";
  test::RanScene r = test::runSceneText(text, 2, Backend::Reference, "lines.toml");
  const Drawing d = renderView(*r.session, r.scene, r.volumes, sceneViews(r.scene, r.volumes).front(), 2);
  ASSERT_GT(d.markCount(), 0u);
  for (const auto& m : d.marks.marks) EXPECT_NEAR(m.size, 0.2 * 72 / 25.4, 1e-4);
  test::expectBadInput([&] { parseSceneText(test::replaceOnce(text, "min_line_mm = 0.2", "min_line_mm = -1"), "l.toml", ""); },
                       {"l.toml:7", "min_line_mm"});
}
