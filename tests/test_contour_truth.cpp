// The contour truth (view/contour_truth.h): on the sphere phantom the
// visible occluding contour is a circle of known radius on the raster,
// orthographic and perspective; a cut keeps its edge out of the truth;
// drawn circles on it, beside it and half of it score as they should; the
// distance transform is exact. And `check-contours` as users run it.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/session.h"
#include "test_support.h"
#include "view/camera.h"
#include "view/contour_truth.h"
#include "view/ray_truth.h"
#include "volume/phantom.h"
#include "volume/volume.h"

namespace vf {
namespace {

constexpr double kPi = 3.14159265358979323846;

const Volume& sphere() {
  static const Volume v(makePhantom(PhantomShape::Sphere, 64));
  return v;
}

Camera frontCamera(bool perspective) {
  CameraSettings s;
  s.perspective = perspective;
  return Camera(s, sphere().windowExtent(), 500, 500, sphere().patientRotation());
}

// The sphere's outline on the page: its centre is the camera's target (the
// page centre), its radius r · scale orthographic, and through the eye
// distance · scale · tan(asin(r / distance)) perspective.
double outlinePoints(const Camera& cam) {
  const double r = analyticShape(PhantomShape::Sphere, 64).radius;
  if (!cam.perspective()) return r * cam.scale();
  const double d = (cam.eye() - cam.target()).length();
  return d * cam.scale() * std::tan(std::asin(r / d));
}

// A circle (or an arc from 0 to `turn` turns) about the page centre, page points.
ContourPolyline circle(const Camera& cam, double radius, double turn = 1.0) {
  ContourPolyline line;
  const int n = 720;
  for (int k = 0; k <= int(n * turn); ++k) {
    const double a = 2 * kPi * double(k) / n;
    line.push_back({float(0.5 * cam.pageWidth() + radius * std::cos(a)),
                    float(0.5 * cam.pageHeight() + radius * std::sin(a))});
  }
  return line;
}

struct Truth {
  ContourGrid grid;
  std::vector<uint8_t> on;
  double radiusPx;
};

Truth sphereTruth(Session& session, bool perspective, const std::function<bool(const Vec3d&)>& keep = {}) {
  const Volume& v = sphere();
  const IsoSurfaceTruth truth(session, v, {v.toNormalised(127.5)}, 2);
  const Camera cam = frontCamera(perspective);
  Truth t{contourGrid(cam, 200), {}, 0.0};
  t.radiusPx = outlinePoints(cam) / t.grid.pixel;
  const auto hits = truth.primaryHits(cam, t.grid.width, t.grid.height, t.grid.pixel, keep, 2);
  t.on = truthContours(hits, t.grid, cam, v.meanVoxelInWindow());
  return t;
}

// Each truth pixel's centre's distance from the outline circle, pixels.
std::vector<double> offCircle(const Truth& t) {
  std::vector<double> off;
  for (int v = 0; v < t.grid.height; ++v)
    for (int u = 0; u < t.grid.width; ++u)
      if (t.on[size_t(v) * size_t(t.grid.width) + size_t(u)])
        off.push_back(std::hypot(u + 0.5 - 0.5 * t.grid.width, v + 0.5 - 0.5 * t.grid.height) - t.radiusPx);
  return off;
}

TEST(ContourTruth, SphereOutlineIsACircleOfKnownRadius) {
  Session session;
  for (bool perspective : {false, true}) {
    const Truth t = sphereTruth(session, perspective);
    ASSERT_EQ(t.grid.width, 200);
    ASSERT_EQ(t.grid.height, 200);
    const auto off = offCircle(t);
    // The inner rim of a digital disk is an 8-connected ring of about
    // 4 sqrt(2) r pixels (one per step along the rim's major axis).
    EXPECT_NEAR(double(off.size()), 4 * std::sqrt(2.0) * t.radiusPx, 0.1 * t.radiusPx) << "perspective " << perspective;
    for (double d : off) {
      // The hit side: inside the outline, within a pixel and a half (the
      // mesh lies within a fraction of a voxel of the exact sphere).
      EXPECT_LT(d, 0.5);
      EXPECT_GT(d, -1.6);
    }
  }
}

TEST(ContourTruth, DrawnCirclesScoreByHowNearTheyRun) {
  Session session;
  const Truth t = sphereTruth(session, false);
  const Camera cam = frontCamera(false);
  const double r = t.radiusPx * t.grid.pixel;
  // On the outline (half a pixel inside, where the hit pixels are).
  const auto on = rasterisePolylines({circle(cam, r - 0.5 * t.grid.pixel)}, t.grid);
  const ContourAgreement same = compareContours(on, t.on, t.grid, 2.0);
  EXPECT_GT(same.precision(), 0.99);
  EXPECT_GT(same.recall(), 0.99);
  // Five pixels outside: nothing within two pixels either way.
  const auto off = rasterisePolylines({circle(cam, r + 5 * t.grid.pixel)}, t.grid);
  const ContourAgreement beside = compareContours(off, t.on, t.grid, 2.0);
  EXPECT_LT(beside.precision(), 0.02);
  EXPECT_LT(beside.recall(), 0.02);
  // Half of it: everything drawn is right, half the outline is found.
  const auto half = rasterisePolylines({circle(cam, r - 0.5 * t.grid.pixel, 0.5)}, t.grid);
  const ContourAgreement part = compareContours(half, t.on, t.grid, 2.0);
  EXPECT_GT(part.precision(), 0.99);
  EXPECT_NEAR(part.recall(), 0.5, 0.04);
  EXPECT_GT(part.f1(), 0.64);
  EXPECT_LT(part.f1(), 0.7);
  // The picture: agreed strokes black, a stroke off the truth red, missed truth blue.
  const auto rgb = disagreementImage(half, t.on, t.grid, 2.0);
  size_t black = 0, red = 0, blue = 0;
  for (size_t i = 0; i < t.grid.size(); ++i) {
    const uint8_t* p = &rgb[3 * i];
    black += p[0] == 0 && p[1] == 0 && p[2] == 0;
    red += p[0] > 200 && p[2] < 100;
    blue += p[2] > 200 && p[0] < 100;
  }
  EXPECT_GT(black, 100u);
  EXPECT_EQ(red, 0u);
  EXPECT_GT(blue, 100u);
}

TEST(ContourTruth, ACutLeavesItsEdgeOutOfTheTruth) {
  // Keep the sphere's lower half (window z <= 0.5; up on the page is +z):
  // the upper rays meet only refused surface and miss, and the straight
  // edge of the cut along the equator is no occluding contour.
  Session session;
  const Truth t = sphereTruth(session, false, [](const Vec3d& w) { return w.z() <= 0.5; });
  const auto off = offCircle(t);
  EXPECT_NEAR(double(off.size()), 2 * std::sqrt(2.0) * t.radiusPx, 0.1 * t.radiusPx);
  size_t upper = 0, inside = 0;
  for (int v = 0; v < t.grid.height; ++v)
    for (int u = 0; u < t.grid.width; ++u) {
      if (!t.on[size_t(v) * size_t(t.grid.width) + size_t(u)]) continue;
      const double x = u + 0.5 - 0.5 * t.grid.width, y = v + 0.5 - 0.5 * t.grid.height;
      upper += y < -1.5;
      inside += std::hypot(x, y) < t.radiusPx - 3;
    }
  EXPECT_EQ(upper, 0u) << "the refused upper half is not drawn";
  EXPECT_EQ(inside, 0u) << "the cut's edge is not a contour";
}

TEST(ContourTruth, DistanceTransformIsExact) {
  const ContourGrid g{37, 23, 1.0};
  std::vector<uint8_t> on(g.size(), 0);
  test::SplitMix rng{5};
  for (int k = 0; k < 9; ++k) on[size_t(rng.next() * double(g.size()))] = 1;
  const auto dt = distanceTransform(on, g);
  for (int v = 0; v < g.height; ++v)
    for (int u = 0; u < g.width; ++u) {
      double best = std::numeric_limits<double>::infinity();
      for (int b = 0; b < g.height; ++b)
        for (int a = 0; a < g.width; ++a)
          if (on[size_t(b) * 37 + size_t(a)]) best = std::min(best, std::hypot(u - a, v - b));
      EXPECT_NEAR(dt[size_t(v) * 37 + size_t(u)], best, 1e-5) << u << "," << v;
    }
  EXPECT_TRUE(std::isinf(distanceTransform(std::vector<uint8_t>(g.size(), 0), g)[0]));
}

TEST(ContourTruth, PathLengthsInMillimetres) {
  // 72 points is an inch.
  const PathLengths p = pathLengths({{{0, 0}, {72, 0}}, {{0, 0}, {0, 36}, {36, 36}}, {{5, 5}, {5, 5 + 7.2f}}});
  EXPECT_EQ(p.paths, 3u);
  EXPECT_NEAR(p.medianMm, 25.4, 1e-4);
  EXPECT_NEAR(p.totalMm, 25.4 * 2.1, 1e-4);
  test::expectBadInput([] { contourGrid(frontCamera(false), 8); }, {"16..16384"});
}

TEST(ContourTruth, CheckContoursCommand) {
  namespace fs = std::filesystem;
  const std::string dir = test::scratchDir();
  test::writeText(dir + "/s.toml",
                  "seed = 1\n[volume]\nphantom = \"sphere\"\nsize = 48\n[camera]\nzoom = 1.4\n"
                  "[output]\nfiles = [\"s.svg\"]\nwidth_mm = 60\nheight_mm = 60\n"
                  "[[swarm]]\nname = \"ball\"\nfilter = true\n"
                  "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.015\n"
                  "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 5\n"
                  "[swarm.visualiser]\ntype = \"SilhouetteFollow\"\nthreshold = 0.4\n");
  const auto r = test::runCli("check-contours -q --json --raster 300 --views 0:0 90:30 --png " + dir +
                              "/d.png " + dir + "/s.toml");
  ASSERT_EQ(r.code, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_EQ(j["rows"].size(), 2u) << r.out;
  for (const auto& row : j["rows"]) {
    for (const char* key : {"precision", "recall", "f1", "paths", "median_path_mm", "truth_s", "draw_s"})
      EXPECT_TRUE(row.contains(key)) << key;
    // A sphere's silhouette is what SilhouetteFollow traces.
    EXPECT_GT(row["precision"].get<double>(), 0.6) << r.out;
    EXPECT_GT(row["recall"].get<double>(), 0.5) << r.out;
  }
  EXPECT_TRUE(fs::exists(dir + "/d-az0_el0.png"));
  EXPECT_TRUE(fs::exists(dir + "/d-az90_el30.png"));
  // Bad input: one line, exit 2, no picture.
  for (const std::string& args : std::vector<std::string>{"--raster 3", "--png " + dir + "/x.gif", "--tolerance -1", "--swarm nobody",
                                  "--views 0:x", "--png " + dir + "/s.toml"}) {
    const auto bad = test::runCli("check-contours -q " + args + " " + dir + "/s.toml");
    EXPECT_EQ(bad.code, 2) << args << ": " << bad.err;
    EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << args << ": " << bad.err;
  }
  EXPECT_FALSE(fs::exists(dir + "/x.gif"));
  std::string dots = test::readText(dir + "/s.toml");
  dots = dots.substr(0, dots.find("[swarm.visualiser]")) + "[swarm.visualiser]\ntype = \"Dots\"\n";
  test::writeText(dir + "/dots.toml", dots);
  const auto none = test::runCli("check-contours -q " + dir + "/dots.toml");
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(none.err.find("no swarm draws contours"), std::string::npos) << none.err;
}

}  // namespace
}  // namespace vf
