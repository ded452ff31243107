// Clean lines on noisy data: with reprojection on, no traced point is flung
// far by a Newton step from a low-gradient speck, so no drawn segment is
// longer than the tracing step allows (issue 21 §1).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "anatomy_support.h"
#include "scene_support.h"
#include "test_support.h"

namespace vf {
namespace {

// A 64³ sphere (radius 20 voxels) with noise of σ 10 grey levels and 60
// flat low-contrast specks on its surface: the kind of field whose flat spots
// threw one Newton step 50 mm on a brain MRI.
std::string writeNoisySphere(const std::string& dir) {
  const test::TestGrid g = test::TestGrid::centredOn(Vec3d(31.5), {64, 64, 64}, Vec3d(1.0), openvdb::math::Mat3d::identity());
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 10.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<Vec3d> specks;
  while (specks.size() < 60) {
    Vec3d d(u(rng), u(rng), u(rng));
    if (d.length() < 0.2 || d.length() > 1.0) continue;
    specks.push_back(Vec3d(31.5) + d * ((20.0 + 3.0 * u(rng)) / d.length()));
  }
  test::writeNrrd(dir + "/noisy.nhdr", g, "float", [&](const Vec3d& p) {
    double v = test::sphereField(p, Vec3d(31.5), 20.0, 6.0) + noise(rng);
    // A speck is a flat plateau just off the iso-value: the gradient
    // vanishes inside it while the value stays near the surface's.
    for (const Vec3d& s : specks) {
      const double r = (p - s).length();
      const double t = std::clamp((4.0 - r) / 1.5, 0.0, 1.0);
      const double w = t * t * (3.0 - 2.0 * t);
      v = v * (1.0 - w) + 129.0 * w;
    }
    return v;
  });
  return dir + "/noisy.nhdr";
}

// The longest segment of the drawing's strokes, in points.
double longestSegment(const Drawing& d) {
  double worst = 0.0;
  for (const Mark& m : d.marks.marks) {
    if (m.kind != Mark::Kind::Stroke) continue;
    for (uint32_t k = 0; k + 1 < m.count; ++k) {
      const PagePoint& a = d.marks.point(m, k);
      const PagePoint& b = d.marks.point(m, k + 1);
      worst = std::max(worst, double(std::hypot(a[0] - b[0], a[1] - b[1])));
    }
  }
  return worst;
}

TEST(CleanLines, NoLongSegmentsOnNoisyDataWithReprojection) {
  const std::string file = writeNoisySphere(test::scratchDir());
  const double length = 0.006;
  const std::string head = "seed = 1\n[volume]\nfile = \"" + file + "\"\n[camera]\nazimuth = 20\nelevation = 25\n"
                           "[output]\nfiles = [\"x.svg\"]\nwidth_mm = 80\nheight_mm = 80\ndpi = 100\n"
                           "[[swarm]]\nname = \"s\"\nfilter = true\n"
                           "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.008\n"
                           "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 10\n"
                           "[[swarm.script]]\ntype = \"Curvature\"\nscale = 1.5\n";
  const std::string hatch = "[swarm.visualiser]\ntype = \"Hatch\"\ndirection = [0, 0, 1]\nsegments = 10\nlength = 0.006\n";
  const std::string contour = "[swarm.visualiser]\ntype = \"SilhouetteFollow\"\nmethod = \"flies\"\nthreshold = 0.5\nsegments = 10\nlength = 0.006\nscale = 1.5\n";
  // Traced on the volume, a contour is a few long strokes of 0.3 mm steps.
  const std::string traced = "[swarm.visualiser]\ntype = \"SilhouetteFollow\"\nstep_mm = 0.3\n";
  for (const std::string& vis : {hatch, contour, traced}) {
    const test::RanScene r = test::runSceneText(head + vis);
    const View view = sceneViews(r.scene, r.volumes).front();
    const Drawing d = renderView(*r.session, r.scene, r.volumes, view, 2);
    size_t strokes = 0;
    for (const Mark& m : d.marks.marks) strokes += m.kind == Mark::Kind::Stroke;
    const bool onVolume = vis == traced;
    ASSERT_GT(strokes, onVolume ? 0u : 100u) << vis;
    const double step = onVolume ? 0.3 * 72.0 / 25.4 : length * view.camera.scale();
    EXPECT_LE(longestSegment(d), 2.0 * step) << vis << "step on the page " << step << " pt";
  }
}

// Issue 21 §7: messages that quote what the user wrote and say what would do.
TEST(CleanLines, MessagesQuoteTheValueAndSuggestTheFix) {
  const std::string dir = test::scratchDir();
  const test::TestGrid g = test::TestGrid::centredOn(Vec3d(8.0), {16, 16, 16}, Vec3d(1.0), openvdb::math::Mat3d::identity());
  test::writeNrrd(dir + "/i16.nhdr", g, "short", [](const Vec3d& p) { return std::clamp(p[0] * 16.0, 0.0, 255.0); });
  const std::string scene = "seed = 1\n[volume]\nfile = \"" + dir + "/i16.nhdr\"\n[output]\nfiles = [\"x.svg\"]\n"
                            "[[swarm]]\nname = \"s\"\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = \"10%\"\nstep = 0.05\n"
                            "[swarm.visualiser]\ntype = \"Dots\"\n";
  test::expectBadInput([&] { parseSceneText(test::replaceOnce(scene, "step = 0.05", "step = 0"), "s.toml", ""); },
                       {"s.toml:11", "'step' must be positive, got 0"});
  test::expectBadInput([&] { parseSceneText(test::replaceOnce(scene, "step = 0.05", "step = -0.0000001"), "s.toml", ""); },
                       {"got -1e-07"});
  test::expectBadInput([&] { parseSceneText(test::replaceOnce(scene, "name = \"s\"", "name = \"s\"\ncolour = \"reed\""), "s.toml", ""); },
                       {"s.toml:8", "\"reed\"", "black, white, red"});
  // 10 % of int16's range is raw -26214.5; the message gives 10 % of the data's.
  test::expectBadInput([&] { test::runSceneText(scene, 2, Backend::Reference, "s.toml"); },
                       {"s.toml:10", "raw -26214.5", "format's range -32768..32767", "iso = 32"});
}

}  // namespace
}  // namespace vf
