// Contours (thesis 5.3.4): SilhouetteFollow's traces keep n·e as it was at
// their fly (eq 5.22); SilhouetteIsodepth's keep their depth (eq 5.24); both
// start only from seen flies near the silhouette, and constant width needs
// the Curvature step.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "surface/curvature.h"
#include "styles/hatch_tracer.h"
#include "scene/runner.h"
#include "output/vdb_writer.h"
#include "scene_support.h"
#include "test_support.h"

using namespace vf;

namespace {

using Ran = test::RanScene;

Ran run(const std::string& text) { return test::runSceneText(text, 2, Backend::Reference, "contour.toml"); }

std::string torusScene(const std::string& visualiser) {
  return "seed = 2\n[volume]\nphantom = \"torus\"\nsize = 80\n[camera]\nazimuth = 20\nelevation = 40\n"
         "[output]\nfiles = [\"t.svg\"]\nwidth_mm = 60\nheight_mm = 60\ndpi = 100\n"
         "[[swarm]]\nname = \"ring\"\nfilter = true\n"
         "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 128\nstep = 0.012\n"
         "[[swarm.script]]\ntype = \"Curvature\"\n"
         "[swarm.visualiser]\n" + visualiser + "\n";
}

// n·e and depth along traces from flies with n·e < 0.3, for one direction rule.
struct Drift { double ne = 0, depth = 0; size_t traces = 0; };
Drift drift(const Ran& r, HatchSettings::Direction dir) {
  const Swarm& s = r.scene.swarms[0].swarm;
  const View view = sceneViews(r.scene, r.volumes).front();
  const CurvatureField field(*r.session, r.volume(), 1.5, 2);
  HatchSettings hs;
  hs.direction = dir;
  hs.camera = &view.camera;
  hs.curvature = &field;
  hs.length = 0.004;
  hs.segments = 10;
  const HatchTracer t(s, r.volume(), s.isoNormalised, hs, 0.012, 2);
  Drift d;
  for (size_t i = 0; i < s.size(); i += 3) {
    const Vec3d p(s.position[i]);
    const double ne0 = Vec3d(s.normal[i]).dot(view.camera.toEye(p));
    if (ne0 < 0.05 || ne0 > 0.3) continue;
    const auto h = t.trace(i, false);
    if (h.points.size() < 11) continue;
    const double depth0 = view.camera.project(p).depth;
    for (const auto& q : h.points) {
      Vec3d g = r.volume().gradient(q);
      g.normalize();
      d.ne = std::max(d.ne, std::abs(-g.dot(view.camera.toEye(q)) - ne0));
      d.depth = std::max(d.depth, std::abs(view.camera.project(q).depth - depth0) / view.camera.scale());
    }
    ++d.traces;
  }
  return d;
}

}  // namespace

TEST(Contours, SilhouetteFollowKeepsNDotEAlongTheTrace) {
  Ran r = run(torusScene("type = \"SilhouetteFollow\""));
  const Drift follow = drift(r, HatchSettings::Direction::Silhouette);
  const Drift iso = drift(r, HatchSettings::Direction::IsoDepth);
  std::printf("torus, 10 segments of 0.004 from flies with n.e in 0.05..0.3: max n.e change %.3f (follow) vs %.3f "
              "(iso-depth); max depth change %.4f vs %.4f window units (%zu traces)\n",
              follow.ne, iso.ne, follow.depth, iso.depth, follow.traces);
  ASSERT_GT(follow.traces, 30u);
  EXPECT_LT(follow.ne, 0.12) << "eq 5.22 keeps the fly on its n.e level";
  EXPECT_LT(follow.ne, iso.ne) << "better than iso-depth lines on a torus";
  EXPECT_LT(iso.depth, 0.002) << "eq 5.24 keeps the depth";
}

TEST(Contours, OnlySeenFliesNearTheSilhouetteStartContours) {
  // One piece per start fly: unchained, so they can be counted.
  Ran r = run(torusScene("type = \"SilhouetteIsodepth\"\nthreshold = 0.2\nsegments = 1\nlength = 0.001\nchain = false"));
  const View view = sceneViews(r.scene, r.volumes).front();
  const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  const Swarm& s = r.scene.swarms[0].swarm;
  size_t expected = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const Vec3d p(s.position[i]);
    if (seen.labels[0][i] == 1 && Vec3d(s.normal[i]).dot(view.camera.toEye(p)) < 0.2) ++expected;
  }
  const Drawing d = visualise(*r.session, r.scene, r.volumes, view, seen);
  ASSERT_GT(expected, 20u);
  EXPECT_LE(d.markCount(), expected);
  EXPECT_GT(double(d.markCount()), 0.6 * double(expected)) << "most short contour pieces survive segment visibility";
}

TEST(Contours, ConstantWidthNeedsTheCurvatureStep) {
  std::string text = torusScene("type = \"SilhouetteFollow\"\nconstant_width = true\nthreshold = 1.5");
  text.erase(text.find("[[swarm.script]]\ntype = \"Curvature\"\n"), std::string("[[swarm.script]]\ntype = \"Curvature\"\n").size());
  Ran r = run(text);
  const View view = sceneViews(r.scene, r.volumes).front();
  test::expectBadInput([&] { renderView(*r.session, r.scene, r.volumes, view, 2); }, {"ring", "Curvature"});
}

TEST(Contours, ConstantWidthDrawsContours) {
  Ran r = run(torusScene("type = \"SilhouetteFollow\"\nconstant_width = true\nthreshold = 1.5"));
  const View view = sceneViews(r.scene, r.volumes).front();
  // Chained into a few long strokes: count their points, not the strokes.
  const Drawing d = renderView(*r.session, r.scene, r.volumes, view, 2);
  size_t points = 0;
  for (const Mark& m : d.marks.marks) points += m.count;
  EXPECT_GT(d.markCount(), 0u);
  EXPECT_GT(points, 100u);
}

namespace {

struct CircleFit { double worst; size_t arcs, marks; };

// Contour points of the sphere phantom (centre 0.5, radius 0.35) seen
// orthographically head-on, against the analytic silhouette circle.
CircleFit sphereContour(const std::string& extra) {
  const std::string text =
      "seed = 2\n[volume]\nphantom = \"sphere\"\nsize = 64\n[camera]\nazimuth = 0\nelevation = 0\n"
      "[output]\nfiles = [\"s.svg\"]\nwidth_mm = 60\nheight_mm = 60\ndpi = 100\n"
      "[[swarm]]\nname = \"ball\"\nfilter = true\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 128\n"
      "step = 0.01\n[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 10\nbackend = \"reference\"\n"
      "[swarm.visualiser]\ntype = \"SilhouetteFollow\"\nthreshold = 0.25\nsegments = 10\nlength = 0.004\n" + extra;
  Ran r = run(text);
  const View view = sceneViews(r.scene, r.volumes).front();
  const Drawing d = renderView(*r.session, r.scene, r.volumes, view, 2);
  const auto centre = view.camera.project(Vec3d(0.5, 0.5, 0.5));
  const double radius = 0.35 * view.camera.scale();  // points
  CircleFit fit{0, 0, d.markCount()};
  std::vector<uint8_t> covered(72, 0);
  for (const auto& m : d.marks.marks)
    for (uint32_t k = 0; k < m.count; ++k) {
      const auto& p = d.marks.point(m, k);
      const double dx = p[0] - centre.x, dy = p[1] - centre.y, rr = std::hypot(dx, dy);
      fit.worst = std::max(fit.worst, std::abs(rr - radius) / radius);
      covered[size_t(std::floor((std::atan2(dy, dx) + M_PI) / (2 * M_PI) * 72.0)) % 72] = 1;
    }
  for (uint8_t c : covered) fit.arcs += c;
  return fit;
}

}  // namespace

TEST(Contours, ASphereSeenOrthographicallyIsOutlinedByItsSilhouetteCircle) {
  // Unchained pieces are the per-fly tracing's (method = "flies"); the
  // default traces the contour on the volume.
  const CircleFit all = sphereContour("method = \"flies\"\nchain = false\n"),
                  spaced = sphereContour("method = \"flies\"\nchain = false\nspacing = 0.01\n"),
                  chained = sphereContour("");
  std::printf("sphere contour: worst distance from the silhouette circle %.1f%% of the radius, %zu of 72 5-degree arcs "
              "covered, %zu strokes; with spacing 0.01: %.1f%%, %zu arcs, %zu strokes; chained (the default): %.1f%%, "
              "%zu arcs, %zu strokes\n",
              100 * all.worst, all.arcs, all.marks, 100 * spaced.worst, spaced.arcs, spaced.marks, 100 * chained.worst,
              chained.arcs, chained.marks);
  // Traced on the volume, the silhouette is one closed stroke (issue 21 §2 and
  // 32 §1: at most 2, within 3 % of the circle).
  EXPECT_LE(chained.marks, 2u);
  EXPECT_GE(chained.arcs, 70u);
  EXPECT_LT(chained.worst, 0.03);
  ASSERT_GT(all.marks, 10u);
  EXPECT_LT(all.worst, 0.06) << "every contour point near the silhouette circle";
  EXPECT_GE(all.arcs, 68u) << "the circle is drawn nearly all round";
  EXPECT_LT(spaced.marks, all.marks / 3) << "spacing drops the overlapping pieces";
  EXPECT_GE(spaced.arcs, 68u) << "and keeps the circle";
  EXPECT_LT(spaced.worst, 0.06);
}

namespace {

// Two spheres side by side, radii 0.09 and 0.27 of the unit cube, as a CT-like
// ramp (the phantoms' profile). Seen from the front, the silhouette of each
// is a circle across which the surface curves as 1/R: an n·e band there is R
// wide on the surface (arc R·asin t), a τ band (eq 5.23) about t wide
// whatever R is, which is the thesis's "approximately constant width".
struct TwoSpheres {
  Vec3d centre[2] = {Vec3d(0.2, 0.5, 0.5), Vec3d(0.64, 0.5, 0.5)};
  double radius[2] = {0.09, 0.27};
};

std::string twoSpheresScene(const std::string& dir) {
  const TwoSpheres g;
  const int n = 128;
  VoxelData v;
  v.dims = {size_t(n), size_t(n), size_t(n)};
  v.type = ScalarType::UInt8;
  v.formatRange = {0.0, 255.0};
  v.values.resize(size_t(n) * n * n);
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const Vec3d p(i / double(n - 1), j / double(n - 1), k / double(n - 1));
        const double d = std::min((p - g.centre[0]).length() - g.radius[0], (p - g.centre[1]).length() - g.radius[1]);
        v.values[(size_t(k) * n + j) * n + i] = float(255.0 * std::clamp(0.5 - d * (n - 1) / 2.0, 0.0, 1.0));
      }
  writeVdb(v, dir + "/spheres.vdb");
  return "seed = 3\n[volume]\nfile = \"" + dir + "/spheres.vdb\"\n[camera]\nazimuth = 0\nelevation = 0\n"
         "[output]\nfiles = [\"s.svg\"]\nwidth_mm = 80\nheight_mm = 80\ndpi = 100\n"
         "[[swarm]]\nname = \"balls\"\nfilter = true\n"
         "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 128\nstep = 0.006\n"
         "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 10\n"
         "[[swarm.script]]\ntype = \"Curvature\"\n"
         "[swarm.visualiser]\ntype = \"SilhouetteFollow\"\nconstant_width = true\n";
}

// The width of each sphere's contour band on its surface: the 90th
// percentile, over the seen flies a rule selects, of the arc from the fly to
// its sphere's silhouette (exact for a sphere: R·asin(n·e) with the true
// normal and e).
std::array<double, 2> bandWidths(const test::RanScene& r, bool constantWidth, double threshold) {
  const TwoSpheres g;
  const Swarm& s = r.scene.swarms[0].swarm;
  const View view = sceneViews(r.scene, r.volumes).front();
  const ViewVisibility seen = sceneVisibility(*r.session, r.scene, r.volumes, view, 2);
  std::vector<double> arc[2];
  for (size_t i = 0; i < s.size(); ++i) {
    if (seen.labels[0][i] != 1) continue;
    const Vec3d p(s.position[i]), e = view.camera.toEye(p);
    const double ne = Vec3d(s.normal[i]).dot(e);
    bool selected = ne < threshold;
    if (constantWidth) {
      const double a = s.kappa1[i] * Vec3d(s.k1[i]).dot(e), b = s.kappa2[i] * Vec3d(s.k2[i]).dot(e);
      selected = std::hypot(a, b) > 0 && ne / std::hypot(a, b) < threshold * seen.spacings[0];
    }
    if (!selected) continue;
    const int which = std::abs((p - g.centre[0]).length() - g.radius[0]) <
                              std::abs((p - g.centre[1]).length() - g.radius[1])
                          ? 0
                          : 1;
    Vec3d n = p - g.centre[which];
    n.normalize();
    arc[which].push_back(g.radius[which] * std::asin(std::clamp(n.dot(e), -1.0, 1.0)));
  }
  std::array<double, 2> out{0, 0};
  for (int w = 0; w < 2; ++w) {
    EXPECT_GT(arc[w].size(), 20u) << "sphere " << w << " has too few contour flies";
    if (arc[w].empty()) continue;
    std::sort(arc[w].begin(), arc[w].end());
    out[size_t(w)] = arc[w][size_t(0.9 * double(arc[w].size() - 1))];
  }
  return out;
}

}  // namespace

TEST(Contours, ConstantWidthBandsKeepTheirWidthAcrossCurvature) {
  // A sphere three times as large gets an n·e band three times as wide on
  // its surface; the τ band should keep about the same width on both.
  const std::string dir = test::scratchDir();
  test::RanScene r = test::runSceneText(twoSpheresScene(dir), 2, Backend::Reference, "spheres.toml");
  const auto byNe = bandWidths(r, false, 0.4), byTau = bandWidths(r, true, 2.0);
  std::printf("contour band width on the surface (90th percentile arc to the silhouette), small / large sphere: "
              "n.e < 0.4: %.4f / %.4f (x%.2f); tau < 2 spacings: %.4f / %.4f (x%.2f)\n",
              byNe[0], byNe[1], byNe[1] / byNe[0], byTau[0], byTau[1], byTau[1] / byTau[0]);
  EXPECT_GT(byNe[1] / byNe[0], 2.4) << "n.e bands should scale with the radius (x3)";
  EXPECT_LT(std::abs(std::log(byTau[1] / byTau[0])), std::log(1.5)) << "tau bands should keep their width";
}

namespace {

// SilhouetteFollow's strokes of a phantom located at Δx 0.015 (no floaters:
// the lattice is fine for outlines), for the camera and extra keys given.
struct Outlined {
  Drawing drawing;
  Camera camera;
};

Outlined phantomContours(const std::string& shape, const std::string& camera, const std::string& extra) {
  const std::string text = "seed = 1\n[volume]\nphantom = \"" + shape + "\"\nsize = 64\n[camera]\n" + camera +
                           "\n[output]\nfiles = [\"c.svg\"]\nwidth_mm = 80\nheight_mm = 80\ndpi = 100\n"
                           "[[swarm]]\nname = \"solid\"\nfilter = true\n[[swarm.script]]\ntype = \"InitIsoBruteforce\"\n"
                           "iso = 127.5\nstep = 0.015\n[swarm.visualiser]\ntype = \"SilhouetteFollow\"\n" + extra;
  Ran r = run(text);
  const View view = sceneViews(r.scene, r.volumes).front();
  return {renderView(*r.session, r.scene, r.volumes, view, 2), view.camera};
}

// The fraction of `samples` points (page) within `tolerance` points of a
// drawn segment.
double coverage(const Drawing& d, const std::vector<std::array<double, 2>>& samples, double tolerance) {
  size_t hit = 0;
  for (const auto& s : samples) {
    bool near = false;
    for (const auto& m : d.marks.marks) {
      for (uint32_t k = 0; k + 1 < m.count && !near; ++k) {
        const auto &a = d.marks.point(m, k), &b = d.marks.point(m, k + 1);
        const double ux = b[0] - a[0], uy = b[1] - a[1], l2 = ux * ux + uy * uy;
        const double t = l2 > 0 ? std::clamp(((s[0] - a[0]) * ux + (s[1] - a[1]) * uy) / l2, 0.0, 1.0) : 0.0;
        near = std::hypot(s[0] - a[0] - t * ux, s[1] - a[1] - t * uy) < tolerance;
      }
      if (near) break;
    }
    hit += near;
  }
  return double(hit) / double(samples.size());
}

}  // namespace

TEST(Contours, ABoxOutlineIsOneStrokeWithOrWithoutSpacing) {
  // The box phantom's outline from a corner: six straight edges and their
  // rounded corners, one closed silhouette. With spacing its pieces were
  // cut against each other along the line into dashes.
  const std::string camera = "azimuth = 35\nelevation = 25";
  for (const std::string spacing : {"0", "0.02", "0.04"}) {
    const Drawing d = phantomContours("box", camera, "spacing = " + spacing + "\n").drawing;
    size_t points = 0;
    for (const auto& m : d.marks.marks) points += m.count;
    EXPECT_LE(d.markCount(), 2u) << "spacing " << spacing;
    EXPECT_GT(points, 300u) << "spacing " << spacing;
  }
}

TEST(Contours, WhereTheScanCutsTheSurfaceTheCutIsTheOutline) {
  // The cylinder phantom runs through the whole volume: its ends are cuts.
  // Seen from above, the bottom cut's front half is the outline of the
  // tube as if closed; walks towards the silhouette there used to follow
  // the clamped values out of the data and draw nothing.
  const std::string camera = "azimuth = 20\nelevation = 30";
  const Outlined with = phantomContours("cylinder", camera, ""), without = phantomContours("cylinder", camera, "cuts = false\n");
  const Camera& cam = with.camera;
  // The front half of the bottom rim (radius 0.3 about the axis, z = 0):
  // the half nearer the eye, less its ends where the sides' silhouettes take over.
  std::vector<std::array<double, 2>> rim;
  const Vec3d e = cam.toEye(Vec3d(0.5, 0.5, 0.0));
  const double towards = std::atan2(e.y(), e.x());
  for (int k = -30; k <= 30; ++k) {
    const double a = towards + k * (M_PI / 2 * 0.8) / 30;
    const auto p = cam.project(Vec3d(0.5 + 0.3 * std::cos(a), 0.5 + 0.3 * std::sin(a), 0.0));
    rim.push_back({p.x, p.y});
  }
  const double covered = coverage(with.drawing, rim, 1.0), before = coverage(without.drawing, rim, 1.0);
  std::printf("cylinder bottom cut: %.0f%% of its front half drawn (%.0f%% with cuts = false), %zu strokes\n",
              100 * covered, 100 * before, with.drawing.markCount());
  EXPECT_GE(covered, 0.95);
  EXPECT_LT(before, 0.2);
  EXPECT_LE(with.drawing.markCount(), 3u);
}

namespace vf {
namespace {

// The keys of the contours traced on the volume refuse what they cannot mean,
// in one line naming the file and the key.
TEST(Contours, TracedContourKeysRefuseBadValues) {
  const std::string head =
      "[volume]\nphantom = \"sphere\"\nsize = 32\n[output]\nfiles = [\"s.svg\"]\n[[swarm]]\nname = \"ball\"\n"
      "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 128\nstep = 0.05\n"
      "[swarm.visualiser]\ntype = \"SilhouetteFollow\"\n";
  const std::vector<std::pair<std::string, std::string>> bad = {
      {"method = \"mesh\"", "'method'"},       {"step_mm = 0", "'step_mm'"},
      {"min_jump_mm = -1", "'min_jump_mm'"},   {"min_length_mm = -0.5", "'min_length_mm'"},
      {"field_scale = 9", "'field_scale'"},    {"method = \"flies\"\nsuggestive = true", "'suggestive'"},
      {"suggestive_angle = 90", "'suggestive_angle'"}};
  for (const auto& [line, key] : bad)
    test::expectBadInput([&] { parseSceneText(head + line + "\n", "s.toml", ""); }, {"s.toml", key});
}

}  // namespace
}  // namespace vf
