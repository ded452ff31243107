// Hatching where the field has no direction (issue 21 §3): on the box
// phantom's flat faces the curvature directions are noise and ρ is 0, so
// the smoothed field swirls; with a fallback direction each face's hatches
// run parallel, where ρ is high (a cylinder) the field keeps its own
// directions, and a hatch stops where the normal turns by more than
// max_turn, so no hatch runs from one face over an edge onto the next.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <set>

#include "scene/runner.h"
#include "scene_support.h"
#include "styles/hatch_tracer.h"
#include "test_support.h"

using namespace vf;

namespace {

using Ran = test::RanScene;

// A phantom located, spread, with curvature and a smoothed field, as the
// hatching samples do (kept small: the box has six faces of ~1,000 flies).
const Ran& fieldOn(const std::string& shape) {
  static std::map<std::string, Ran> cache;
  auto it = cache.find(shape);
  if (it != cache.end()) return it->second;
  const std::string text = "seed = 1\n[volume]\nphantom = \"" + shape + "\"\nsize = 64\n[output]\nfiles = [\"b.svg\"]\n"
                           "[[swarm]]\nname = \"solid\"\n"
                           "[[swarm.script]]\ntype = \"InitIsoBruteforce\"\niso = 127.5\nstep = 0.018\n"
                           "[[swarm.script]]\ntype = \"DistributeFloaters\"\nsteps = 8\n"
                           "[[swarm.script]]\ntype = \"Curvature\"\nscale = 1.5\n"
                           "[[swarm.script]]\ntype = \"SmoothField\"\nsteps = 20\n"
                           "[swarm.visualiser]\ntype = \"Dots\"\n";
  return cache.emplace(shape, test::runSceneText(text, 2, Backend::Reference, "flat.toml")).first->second;
}

// The flat face a unit normal lies on (0..5: −x, +x, −y, +y, −z, +z), or
// −1 where it is more than `toleranceDeg` from every axis (edges, corners).
int faceOf(const Vec3d& n, double toleranceDeg) {
  for (int k = 0; k < 3; ++k)
    if (std::abs(n[k]) >= std::cos(toleranceDeg * M_PI / 180.0)) return 2 * k + (n[k] > 0);
  return -1;
}

Vec3d unitNormal(const Volume& v, const Vec3d& p) {
  const Vec3d g = v.gradient(p);
  return g / g.length();
}

struct FaceFigures {
  std::array<double, 6> spreadDeg{};  // axial circular spread of segment directions per face
  std::array<size_t, 6> segments{};
  size_t hatches = 0, crossing = 0;   // hatches with points on two faces
};

// Every fly's first hatch, measured. Directions are axial (a hatch has no
// way), so the spread is that of the doubled angles, halved:
// sqrt(−2 ln R) / 2 for the mean resultant length R.
FaceFigures measure(const Ran& r, const HatchSettings& hs) {
  const Swarm& s = r.scene.swarms[0].swarm;
  const HatchTracer t(s, r.volume(), s.isoNormalised, hs, 0.018, 2);
  std::array<double, 6> c{}, sn{};
  FaceFigures f;
  for (size_t i = 0; i < s.size(); ++i) {
    const HatchTracer::Hatch h = t.trace(i, false);
    if (h.points.size() < 2) continue;
    ++f.hatches;
    std::set<int> faces;
    for (const Vec3d& p : h.points) {
      const int face = faceOf(unitNormal(r.volume(), p), 10.0);
      if (face >= 0) faces.insert(face);
    }
    f.crossing += faces.size() > 1;
    for (size_t k = 0; k + 1 < h.points.size(); ++k) {
      const Vec3d m = (h.points[k] + h.points[k + 1]) * 0.5, d = h.points[k + 1] - h.points[k];
      const int face = faceOf(unitNormal(r.volume(), m), 5.0);
      if (face < 0) continue;
      const int axis = face / 2, u = (axis + 1) % 3, v = (axis + 2) % 3;
      const double theta = std::atan2(d[v], d[u]);
      c[size_t(face)] += std::cos(2 * theta);
      sn[size_t(face)] += std::sin(2 * theta);
      ++f.segments[size_t(face)];
    }
  }
  for (size_t k = 0; k < 6; ++k) {
    const double R = f.segments[k] ? std::hypot(c[k], sn[k]) / double(f.segments[k]) : 0.0;
    f.spreadDeg[k] = R > 0 ? std::sqrt(-2.0 * std::log(std::min(1.0, R))) / 2.0 * 180.0 / M_PI : 90.0;
  }
  return f;
}

HatchSettings fieldHatches() {
  HatchSettings hs;
  hs.direction = HatchSettings::Direction::Field;
  hs.segments = 10;
  hs.length = 0.004;
  return hs;
}

HatchSettings withFallback(HatchSettings hs) {
  hs.fallback.kind = HatchSettings::Fallback::Kind::Vector;
  hs.fallback.vector = Vec3d(0, 0, 1);
  hs.fallback.second = Vec3d(1, 0, 0);
  return hs;
}

}  // namespace

TEST(FlatFaces, AFallbackHatchesEveryFaceInParallel) {
  const Ran& r = fieldOn("box");
  const FaceFigures before = measure(r, fieldHatches()), after = measure(r, withFallback(fieldHatches()));
  double worstBefore = 0, worstAfter = 0;
  for (size_t k = 0; k < 6; ++k) {
    ASSERT_GT(after.segments[k], 500u) << "face " << k;
    worstBefore = std::max(worstBefore, before.spreadDeg[k]);
    worstAfter = std::max(worstAfter, after.spreadDeg[k]);
    EXPECT_LE(after.spreadDeg[k], 5.0) << "face " << k;
  }
  std::printf("box faces, circular spread of hatch directions: field %.1f° worst, with fallback %.2f° worst\n",
              worstBefore, worstAfter);
  // Without the fallback the field is noise on the faces: the test can tell.
  EXPECT_GT(worstBefore, 15.0);
}

TEST(FlatFaces, WhereTheFieldIsReliableItKeepsItsDirections) {
  // A cylinder along z: ρ = 1 everywhere, d1 runs round it and d2 along
  // it. A fallback across the axis changes no hatch; one along it makes
  // single hatches take the field's other family, d2, and still follow it.
  const Ran& r = fieldOn("cylinder");
  const Swarm& s = r.scene.swarms[0].swarm;
  HatchSettings across = withFallback(fieldHatches()), along = across;
  across.fallback.vector = Vec3d(1, 0, 0);
  across.fallback.second = Vec3d(0, 1, 0);
  const HatchTracer plain(s, r.volume(), s.isoNormalised, fieldHatches(), 0.018, 2);
  const HatchTracer roundIt(s, r.volume(), s.isoNormalised, across, 0.018, 2);
  const HatchTracer alongIt(s, r.volume(), s.isoNormalised, along, 0.018, 2);
  auto axial = [](const HatchTracer::Hatch& h) {
    const Vec3d d = h.points.back() - h.points.front();
    return std::abs(d.z()) / d.length();
  };
  size_t same = 0, traced = 0, round = 0, lengthwise = 0;
  for (size_t i = 0; i < s.size(); i += 3) {
    if (s.position[i].z() < 0.1 || s.position[i].z() > 0.9) continue;  // the open ends
    const HatchTracer::Hatch a = plain.trace(i, false), b = roundIt.trace(i, false), c = alongIt.trace(i, false);
    if (a.points.size() < 2 || b.points.size() < 2 || c.points.size() < 2) continue;
    ++traced;
    // The same polyline, perhaps traced the other way (the field is unoriented).
    const std::vector<Vec3d> reversed(b.points.rbegin(), b.points.rend());
    same += a.points == b.points || a.points == reversed;
    round += axial(a) < 0.2;
    lengthwise += axial(c) > 0.98;
  }
  ASSERT_GT(traced, 300u);
  EXPECT_GE(double(round) / double(traced), 0.95);
  EXPECT_GE(double(same) / double(traced), 0.95);
  EXPECT_GE(double(lengthwise) / double(traced), 0.95);
}

TEST(FlatFaces, NoHatchRunsOverAnEdge) {
  // Hatches long enough (0.08 each way, the edges' rounding radius) to run
  // from a face round an edge onto the next one.
  const Ran& r = fieldOn("box");
  HatchSettings hs = withFallback(fieldHatches());
  hs.segments = 20;
  hs.length = 0.008;
  hs.maxTurnDegrees = 0;
  const FaceFigures free = measure(r, hs);
  hs.maxTurnDegrees = kDefaultMaxTurnDegrees;
  const FaceFigures stopped = measure(r, hs);
  std::printf("box, 0.16-long hatches over edges: %zu of %zu without a turn limit, %zu with max_turn %g°\n",
              free.crossing, free.hatches, stopped.crossing, kDefaultMaxTurnDegrees);
  EXPECT_GT(free.crossing, 100u);
  EXPECT_EQ(stopped.crossing, 0u);
  EXPECT_GT(stopped.hatches, free.hatches * 9 / 10);
}

TEST(FlatFaces, TheViewUpFallbackFollowsTheCamera) {
  // From the front (azimuth 0, elevation 0) the view's up is z and its
  // right x: the same hatches as the vector fallback z. Rolled a quarter
  // turn, the side faces' hatches turn with it.
  const Ran& r = fieldOn("box");
  const Swarm& s = r.scene.swarms[0].swarm;
  CameraSettings cs;
  const Camera front(cs, r.volume().windowExtent(), 200, 200);
  cs.rollDeg = 90;
  const Camera rolled(cs, r.volume().windowExtent(), 200, 200);
  HatchSettings up = fieldHatches();
  up.fallback.kind = HatchSettings::Fallback::Kind::ViewUp;
  up.camera = &front;
  HatchSettings upRolled = up;
  upRolled.camera = &rolled;
  const HatchTracer byVector(s, r.volume(), s.isoNormalised, withFallback(fieldHatches()), 0.018, 2);
  const HatchTracer byView(s, r.volume(), s.isoNormalised, up, 0.018, 2);
  const HatchTracer byRolled(s, r.volume(), s.isoNormalised, upRolled, 0.018, 2);
  size_t same = 0, turned = 0, onFront = 0;
  for (size_t i = 0; i < s.size(); ++i) {
    const HatchTracer::Hatch a = byVector.trace(i, false), b = byView.trace(i, false), c = byRolled.trace(i, false);
    same += a.points == b.points;
    if (faceOf(unitNormal(r.volume(), Vec3d(s.position[i])), 5.0) / 2 != 1 || c.points.size() < 2) continue;
    ++onFront;  // a ±y face, seen face on
    const Vec3d d = c.points.back() - c.points.front();
    turned += std::abs(d.x()) > 0.98 * d.length();
  }
  EXPECT_EQ(same, s.size());
  ASSERT_GT(onFront, 500u);
  EXPECT_GE(double(turned) / double(onFront), 0.95);
}
