// [[clip]] cuts (scene/clip_drawing.h): the outline is one stroke per closed
// curve of the cut, cuts are hidden by nearer filtering swarms, and
// fill = "hatch" lines the cut face with parallel page lines at its spacing
// and angle, inside the material only.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "anatomy_support.h"
#include "scene/clip_drawing.h"
#include "scene_support.h"
#include "test_support.h"

namespace vf {
namespace {

const Vec3d kC(23.5, 23.5, 23.5);

std::string volumeText(const std::string& file) {
  return "seed = 1\n[[volume]]\nname = \"v\"\nfile = \"" + file +
         "\"\n[camera]\nazimuth = 30\nelevation = 20\n[output]\nfiles = [\"x.svg\"]\nwidth_mm = 60\nheight_mm = 60\ndpi = 100\n";
}

std::string swarm(const std::string& name, const std::string& iso, bool filter = true) {
  return "[[swarm]]\nname = \"" + name + "\"\nfilter = " + (filter ? "true" : "false") +
         "\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = " + iso + "\nstep = 0.01\n[swarm.visualiser]\ntype = \"Dots\"\n";
}

// The anterior half (y < 23.5) removed; the camera looks from the front.
std::string clip(const std::string& swarms, const std::string& extra) {
  return "[[clip]]\npoint = [23.5, 23.5, 23.5]\nnormal = [0, -1, 0]\nswarms = [" + swarms + "]\n" + extra;
}

std::string writeField(const std::function<double(const Vec3d&)>& f) {
  const std::string path = test::scratchDir() + "/field.nhdr";
  test::writeNrrd(path, test::TestGrid::centredOn(kC, {48, 48, 48}, Vec3d(1.0), openvdb::math::Mat3d::identity()),
                  "float", f);
  return path;
}

struct Cut {
  test::RanScene run;
  std::unique_ptr<View> view;
  MarkList marks;
};

Cut drawCut(const std::string& text, size_t swarmIndex) {
  Cut c{test::runSceneText(text), nullptr, {}};
  c.view = std::make_unique<View>(sceneViews(c.run.scene, c.run.volumes).front());
  drawClipCuts(*c.run.session, c.run.scene, swarmIndex, c.run.volumes, *c.view, c.marks);
  return c;
}

// A page point of the camera's page back on the plane y = 23.5 (patient),
// orthographic: its distance from the centre in mm.
double radiusOnPlane(const Cut& c, const PagePoint& q) {
  const Camera& cam = c.view->camera;
  const Volume& v = c.run.volume();
  const double rx = (q[0] - 0.5 * cam.pageWidth()) / cam.scale(), ry = (0.5 * cam.pageHeight() - q[1]) / cam.scale();
  const Vec3d o = cam.eye() + cam.right() * rx + cam.up() * ry, d = cam.forward();
  const Vec3d p0 = v.patientToWindow(kC);
  Vec3d n = v.patientToWindow(kC + Vec3d(0, 1, 0)) - p0;
  n.normalize();
  const Vec3d w = o + d * ((p0 - o).dot(n) / d.dot(n));
  return (v.windowToPatient(w) - kC).length();
}

std::vector<std::vector<PagePoint>> strokes(const MarkList& m) {
  std::vector<std::vector<PagePoint>> out;
  for (const Mark& k : m.marks)
    if (k.kind == Mark::Kind::Stroke)
      out.emplace_back(m.points.begin() + k.first, m.points.begin() + k.first + k.count);
  return out;
}

TEST(ClipSection, TheOutlineOfACutSphereIsOneClosedStroke) {
  const std::string file = writeField([](const Vec3d& p) { return test::sphereField(p, kC, 14.0); });
  const Cut c = drawCut(volumeText(file) + swarm("ball", "127.5") + clip("\"ball\"", "outline = true\n"), 0);
  const auto s = strokes(c.marks);
  ASSERT_EQ(s.size(), 1u);
  EXPECT_GT(s[0].size(), 50u);
  EXPECT_EQ(s[0].front()[0], s[0].back()[0]);
  EXPECT_EQ(s[0].front()[1], s[0].back()[1]);
  for (const PagePoint& q : s[0]) EXPECT_NEAR(radiusOnPlane(c, q), 14.0, 0.3);
}

TEST(ClipSection, HatchLinesFillTheCutDiscAtTheirSpacingAndAngle) {
  const std::string file = writeField([](const Vec3d& p) { return test::sphereField(p, kC, 14.0); });
  const Cut c = drawCut(volumeText(file) + swarm("ball", "127.5") +
                            clip("\"ball\"", "fill = \"hatch\"\nfill_spacing_mm = 1.5\nfill_angle = 30\n"), 0);
  const auto s = strokes(c.marks);
  ASSERT_GT(s.size(), 5u);
  const double th = 30.0 * M_PI / 180.0, mx = std::sin(th), my = std::cos(th);
  std::vector<double> offsets;
  for (const auto& l : s) {
    ASSERT_EQ(l.size(), 2u);
    const double a = std::atan2(-(l[1][1] - l[0][1]), l[1][0] - l[0][0]) * 180.0 / M_PI;
    EXPECT_NEAR(std::fmod(a + 360.0, 180.0), 30.0, 0.05);
    // Both ends on the disc's rim: a solid disc's lines run from rim to rim.
    for (const PagePoint& q : l) EXPECT_NEAR(radiusOnPlane(c, q), 14.0, 0.3);
    offsets.push_back(l[0][0] * mx + l[0][1] * my);
  }
  std::sort(offsets.begin(), offsets.end());
  const double spacing = 1.5 * 72.0 / 25.4;
  for (size_t k = 1; k < offsets.size(); ++k) EXPECT_NEAR(offsets[k] - offsets[k - 1], spacing, 0.01);
  // The lines fill the disc: across them, they span its projection to
  // within a spacing at each side.
  double lo = 1e9, hi = -1e9;
  for (int k = 0; k < 360; ++k) {
    const double a = k * M_PI / 180.0;
    const Vec3d p = kC + Vec3d(14.0 * std::cos(a), 0.0, 14.0 * std::sin(a));
    const auto q = c.view->camera.project(c.run.volume().patientToWindow(p));
    lo = std::min(lo, q.x * mx + q.y * my);
    hi = std::max(hi, q.x * mx + q.y * my);
  }
  EXPECT_GT(offsets.front(), lo);
  EXPECT_LT(offsets.front(), lo + spacing);
  EXPECT_LT(offsets.back(), hi);
  EXPECT_GT(offsets.back(), hi - spacing);
}

TEST(ClipSection, AHollowShellLeavesItsHoleUnlined) {
  const std::string file = writeField(
      [](const Vec3d& p) { return std::min(test::sphereField(p, kC, 16.0), 255.0 - test::sphereField(p, kC, 8.0)); });
  const Cut c = drawCut(volumeText(file) + swarm("shell", "127.5") +
                            clip("\"shell\"", "outline = true\nfill = \"hatch\"\nfill_spacing_mm = 1\n"), 0);
  size_t outlines = 0, lines = 0;
  for (const auto& l : strokes(c.marks)) {
    if (l.size() > 2) {
      ++outlines;
      continue;
    }
    ++lines;
    // Every point of the line lies in the ring 8..16 mm.
    for (int k = 0; k <= 10; ++k) {
      const PagePoint q{l[0][0] + (l[1][0] - l[0][0]) * float(k) / 10.0f, l[0][1] + (l[1][1] - l[0][1]) * float(k) / 10.0f};
      const double r = radiusOnPlane(c, q);
      EXPECT_GT(r, 8.0 - 0.3);
      EXPECT_LT(r, 16.0 + 0.3);
    }
  }
  EXPECT_EQ(outlines, 2u) << "the outer and the inner circle";
  EXPECT_GT(lines, 10u);
}

// Concentric spheres on one volume: inner at r = 9.6, outer at r = 16.8.
std::string concentric() {
  return volumeText(writeField([](const Vec3d& p) { return 255.0 * std::clamp(1.0 - (p - kC).length() / 24.0, 0.0, 1.0); }));
}

TEST(ClipSection, AnUncutOuterSurfaceHidesTheInnerCut) {
  const std::string cutInner = clip("\"inner\"", "outline = true\nfill = \"hatch\"\n");
  const Cut hidden = drawCut(concentric() + swarm("inner", "153") + swarm("outer", "76.5") + cutInner, 0);
  EXPECT_EQ(strokes(hidden.marks).size(), 0u) << "the outer sphere hides the whole cut";
  // A transparent outer surface (filter = false) hides nothing.
  const Cut through = drawCut(concentric() + swarm("inner", "153") + swarm("outer", "76.5", false) + cutInner, 0);
  EXPECT_GT(strokes(through.marks).size(), 5u);
  // The outer cut by the same plane: the inner's cut shows, its outline whole.
  const Cut open = drawCut(concentric() + swarm("inner", "153") + swarm("outer", "76.5") + cutInner + clip("\"outer\"", ""), 0);
  const auto s = strokes(open.marks);
  size_t outlines = 0;
  for (const auto& l : s) outlines += l.size() > 2;
  EXPECT_EQ(outlines, 1u);
  EXPECT_EQ(s.size(), strokes(through.marks).size());
}

TEST(ClipSection, BadFillKeysAreRefusedNamingTheKey) {
  const std::string base = "seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 32\n[output]\nfiles = [\"x.svg\"]\n" + swarm("s", "127.5");
  auto parse = [&](const std::string& extra) {
    parseSceneText(base + "[[clip]]\npoint = [0, 0, 0]\nnormal = [0, 1, 0]\n" + extra, "bad.toml", "");
  };
  test::expectBadInput([&] { parse("fill = \"dots\"\n"); }, {"bad.toml", "clip 1", "'fill'", "hatch"});
  test::expectBadInput([&] { parse("fill = \"hatch\"\nfill_spacing_mm = 0\n"); }, {"bad.toml", "clip 1", "fill_spacing_mm"});
  test::expectBadInput([&] { parse("fill = \"hatch\"\nfill_angle = 1000\n"); }, {"bad.toml", "clip 1", "fill_angle"});
  test::expectBadInput([&] { parse("fill_spacing = 1\n"); }, {"bad.toml", "fill_spacing"});
}

}  // namespace
}  // namespace vf
