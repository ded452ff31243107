// The ray-cast visibility truth: the mesh lies on the trilinear iso-surface
// (probed with mesh-only rays, since the mesh is only reachable through
// them), it and the near field stop at the data's box without caps, and the
// hybrid hides exactly what a closed surface hides on the sphere, on nested
// spheres and on a shell, orthographic and perspective, whatever the thread
// count and whether points sit a little inside or outside the surface. On
// the real scans: the experiment behind the defaults in ray_truth.h, against
// a finely sampled reference. The truth's timings are `volumeflies bench
// visibility`'s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <vector>

#include "core/session.h"
#include "core/parallel.h"
#include "core/random.h"
#include "view/camera.h"
#include "test_support.h"
#include "view/ray_truth.h"
#include "volume/loaders/loaders.h"
#include "volume/phantom.h"
#include "volume/volume.h"

namespace vf {
namespace {

constexpr double kPi = 3.14159265358979323846;

// A camera whose eye lies in direction `toEye` (window axes, unit) from the
// window centre; `distance` 0 frames the data (perspective) or puts the eye
// at infinity (orthographic).
Camera cameraTowards(const Volume& v, const Vec3d& toEye, bool perspective, double distance = 0.0) {
  // Camera angles are given in the patient frame.
  const Vec3d d = v.patientRotation() * toEye;
  CameraSettings s;
  s.perspective = perspective;
  s.distance = distance;
  s.elevationDeg = std::asin(std::clamp(d[2], -1.0, 1.0)) * 180.0 / kPi;
  s.azimuthDeg = std::atan2(d[0], -d[1]) * 180.0 / kPi;
  return Camera(s, v.windowExtent(), 500, 500, v.patientRotation());
}

// A perspective camera with its eye at `eye` (window coordinates).
Camera eyeAt(const Volume& v, const Vec3d& eye) {
  const Vec3d offset = eye - v.windowExtent() * 0.5;
  const double distance = offset.length();
  EXPECT_GT(distance, 1e-6);
  return cameraTowards(v, offset / distance, true, distance);
}

Vec3d randomUnit(uint64_t seed, uint64_t i) {
  const double z = 2.0 * uniform01(seed, 1, i) - 1.0, phi = 2.0 * kPi * uniform01(seed, 2, i);
  const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
  return Vec3d(r * std::cos(phi), r * std::sin(phi), z);
}

// Mesh-only rays starting `start` from the particle.
TruthRays meshRays(double start) { return TruthRays{start, 0.0, 0.0}; }

// Distance from `from` along unit `dir` to the first mesh crossing within
// `length`, by bisection on the ray's start (a ray starting beyond the last
// crossing sees the eye placed at the segment's end); NaN when the segment
// crosses nothing. Assumes at most one crossing on the segment.
double firstCrossing(const IsoSurfaceTruth& truth, const Volume& v, const Vec3d& from, const Vec3d& dir,
                     double length) {
  const Camera cam = eyeAt(v, from + dir * length);
  const std::vector<Vec3f> pos{Vec3f(from)};
  const std::vector<uint8_t> one{1};
  auto seen = [&](double start) { return truth.visible(pos, one, cam, meshRays(start), 1)[0] != 0; };
  if (seen(0.0)) return std::numeric_limits<double>::quiet_NaN();
  double lo = 0.0, hi = length;
  for (int k = 0; k < 24; ++k) {
    const double mid = 0.5 * (lo + hi);
    (seen(mid) ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

struct SurfacePoints {
  std::vector<Vec3f> position;
  std::vector<Vec3d> normal;  // outward: towards lower values, as flies carry it
};

// Points on the trilinear iso-surface, as FindIsoHillclimber leaves flies but
// tighter: random points in random surface-crossing cells, moved by Newton
// steps until |F|/|∇F| < 0.01 voxel. Deterministic.
SurfacePoints surfacePoints(const Volume& v, double iso, size_t count, uint64_t seed) {
  const auto& d = v.dims();
  const auto& dense = v.dense();
  std::vector<size_t> cells;
  auto at = [&](size_t i, size_t j, size_t k) { return dense[i + d[0] * (j + d[1] * k)]; };
  for (size_t k = 0; k + 1 < d[2]; ++k)
    for (size_t j = 0; j + 1 < d[1]; ++j)
      for (size_t i = 0; i + 1 < d[0]; ++i) {
        float lo = at(i, j, k), hi = lo;
        for (int c = 1; c < 8; ++c) {
          const float x = at(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1));
          lo = std::min(lo, x);
          hi = std::max(hi, x);
        }
        if (lo < iso && hi >= iso) cells.push_back(i + d[0] * (j + d[1] * k));
      }
  SurfacePoints out;
  if (cells.empty()) return out;
  const double voxel = v.meanVoxelInWindow();
  for (size_t n = 0; n < count; ++n) {
    const size_t c = cells[size_t(uniform01(seed, 3, n) * double(cells.size()))];
    Vec3d ijk(double(c % d[0]), double((c / d[0]) % d[1]), double(c / (d[0] * d[1])));
    for (int a = 0; a < 3; ++a) ijk[a] += uniform01(seed, 4 + uint64_t(a), n);
    Vec3d p = v.indexToWindow(ijk);
    bool converged = false;
    Vec3d g;
    for (int it = 0; it < 30 && !converged; ++it) {
      g = v.gradient(p);
      const double gg = g.lengthSqr();
      if (!(gg > 0.0)) break;
      const double f = double(v.value(p)) - iso;
      if (std::abs(f) / std::sqrt(gg) < 0.01 * voxel) {
        converged = true;
        break;
      }
      Vec3d step = g * (f / gg);
      if (step.length() > voxel) step *= voxel / step.length();
      p -= step;
      for (int a = 0; a < 3; ++a) p[a] = std::clamp(p[a], 0.0, v.windowExtent()[a]);
    }
    if (!converged) continue;
    out.position.push_back(Vec3f(p));
    out.normal.push_back(-g / g.length());
  }
  return out;
}

const Volume& spherePhantom() {
  static const Volume v(makePhantom(PhantomShape::Sphere, 64));
  return v;
}

size_t count(const std::vector<uint8_t>& x) { return size_t(std::count(x.begin(), x.end(), uint8_t(1))); }

// ---------------------------------------------------------------------------

TEST(RayTruthMesh, SphereLiesOnTheAnalyticSurface) {
  Session session;
  const Volume& v = spherePhantom();
  const IsoSurfaceTruth truth(session, v, {0.5}, 2);
  ASSERT_GT(truth.triangleCount(), 1000u);
  const AnalyticShape s = analyticShape(PhantomShape::Sphere, 64);
  const double voxel = v.meanVoxelInWindow(), a = 2.0 * voxel;
  double worst = 0.0;
  for (uint64_t i = 0; i < 300; ++i) {
    const Vec3d u = randomUnit(7, i);
    const double t = firstCrossing(truth, v, s.centre + u * (s.radius - a), u, 2.0 * a);
    ASSERT_FALSE(std::isnan(t)) << "hole in the mesh towards " << u;
    worst = std::max(worst, std::abs(t - a) / voxel);
  }
  std::printf("sphere: mesh radius within %.4f voxel of the analytic radius\n", worst);
  EXPECT_LT(worst, 0.1);
}

TEST(RayTruthMesh, HeadFollowsTheTrilinearSurface) {
  Session session;
  // The head's noise and thin bone make a rougher surface than the sphere.
  const Volume v(makePhantom(PhantomShape::Head, 96));
  for (double raw : {40.0, 150.0}) {
    const double iso = v.toNormalised(raw);
    const IsoSurfaceTruth truth(session, v, {iso}, 2);
    const SurfacePoints sp = surfacePoints(v, iso, 400, 11);
    ASSERT_GT(sp.position.size(), 350u);
    const double voxel = v.meanVoxelInWindow(), a = voxel;
    std::vector<double> err;
    size_t holes = 0;
    for (size_t i = 0; i < sp.position.size(); ++i) {
      const Vec3d n = sp.normal[i];
      const double t = firstCrossing(truth, v, Vec3d(sp.position[i]) - n * a, n, 2.0 * a);
      if (std::isnan(t)) ++holes;
      else err.push_back(std::abs(t - a) / voxel);
    }
    std::sort(err.begin(), err.end());
    const double median = err[err.size() / 2], p95 = err[err.size() * 95 / 100], worst = err.back();
    std::printf("head iso %.0f: |mesh - trilinear| along the normal: median %.3f, 95%% %.3f, max %.3f voxel; "
                "%zu of %zu probes found no crossing within ±1 voxel\n",
                raw, median, p95, worst, holes, sp.position.size());
    EXPECT_LT(median, 0.05);
    EXPECT_LT(p95, 0.25);
    EXPECT_LE(holes, sp.position.size() / 100);
  }
}

TEST(RayTruthMesh, StopsAtTheBorderWithoutCaps) {
  Session session;
  // The cylinder runs through the volume along z: clamped sampling has no
  // surface across its ends, so a ray along the axis leaves the data; so it
  // does for the near field, which marches through the cylinder's inside.
  const Volume v(makePhantom(PhantomShape::Cylinder, 48));
  const IsoSurfaceTruth truth(session, v, {0.5}, 1);
  const double voxel = v.meanVoxelInWindow();
  std::vector<Vec3f> onAxis;
  for (double z : {0.1, 0.5, 0.9}) onAxis.push_back(Vec3f(0.5f, 0.5f, float(z)));
  // ...while the wall reaches the end faces themselves, not half a voxel short.
  std::vector<Vec3f> nearEnds;
  for (double z : {0.2 * voxel, 1.0 - 0.2 * voxel}) nearEnds.push_back(Vec3f(0.5f, 0.5f, float(z)));
  // Points on the wall a fifth of a voxel from the end faces, looking out
  // along the wall: nothing closes the ends, so they are seen.
  std::vector<Vec3f> wallEnds;
  const double radius = analyticShape(PhantomShape::Cylinder, 48).radius;
  for (double z : {0.2 * voxel, 1.0 - 0.2 * voxel})
    for (int k = 0; k < 8; ++k)
      wallEnds.push_back(Vec3f(Vec3d(0.5 + radius * std::cos(k * kPi / 4), 0.5 + radius * std::sin(k * kPi / 4), z)));
  for (const TruthRays& rays : {meshRays(0.0), defaultTruthRays(v)}) {
    const char* what = rays.nearField > 0 ? "hybrid" : "mesh";
    for (double zdir : {1.0, -1.0})
      for (bool perspective : {false, true})
        EXPECT_EQ(count(truth.visible(onAxis, std::vector<uint8_t>(3, 1), cameraTowards(v, Vec3d(0, 0, zdir), perspective),
                                      rays, 1)),
                  3u)
            << what;
    for (const Vec3d& side : {Vec3d(1, 0, 0), Vec3d(0, -1, 0), Vec3d(0.6, 0.8, 0)})
      EXPECT_EQ(count(truth.visible(nearEnds, std::vector<uint8_t>(2, 1), cameraTowards(v, side, false), rays, 1)), 0u)
          << what << " " << side;
  }
  const TruthRays rays = defaultTruthRays(v);
  const std::vector<uint8_t> all(wallEnds.size(), 1);
  const auto down = truth.visible(wallEnds, all, cameraTowards(v, Vec3d(0, 0, -1), false), rays, 1);
  const auto up = truth.visible(wallEnds, all, cameraTowards(v, Vec3d(0, 0, 1), false), rays, 1);
  for (size_t i = 0; i < wallEnds.size(); ++i) EXPECT_EQ(i < 8 ? down[i] : up[i], 1) << i;
}

// ---------------------------------------------------------------------------

// Points on the analytic sphere, optionally moved `offset` along the outward
// normal, n·e for each, and the truth's answer.
struct SphereCase {
  std::vector<Vec3f> position;
  std::vector<double> facing;  // n·e
  std::vector<uint8_t> seen;
};
SphereCase sphereCase(const IsoSurfaceTruth& truth, const Volume& v, double radius, const Camera& cam,
                      size_t n, uint64_t seed, int threads = 1, double offset = 0.0) {
  SphereCase c;
  const Vec3d centre(0.5, 0.5, 0.5);
  for (size_t i = 0; i < n; ++i) {
    const Vec3d u = randomUnit(seed, i);
    const Vec3d p = centre + u * (radius + offset);
    c.position.push_back(Vec3f(p));
    c.facing.push_back(u.dot(cam.toEye(p)));
  }
  c.seen = truth.visible(c.position, std::vector<uint8_t>(n, 1), cam, defaultTruthTolerance(v), threads);
  return c;
}

TEST(RayTruthSphere, FrontVisibleBackHidden) {
  Session session;
  const Volume& v = spherePhantom();
  const IsoSurfaceTruth truth(session, v, {0.5}, 2);
  const double radius = analyticShape(PhantomShape::Sphere, 64).radius, voxel = v.meanVoxelInWindow();
  // On the surface, and a twentieth of a voxel inside or outside it: the
  // answer belongs to the surface point, down to the rim.
  for (double offset : {0.0, -0.05, 0.05})
    for (bool perspective : {false, true})
      for (int view = 0; view < 6; ++view) {
        const Camera cam = cameraTowards(v, randomUnit(99, uint64_t(view)), perspective);
        const SphereCase c = sphereCase(truth, v, radius, cam, 4000, 5 + uint64_t(view), 1, offset * voxel);
        size_t front = 0, frontSeen = 0, back = 0, backSeen = 0, rimSeen = 0, rim = 0;
        for (size_t i = 0; i < c.seen.size(); ++i) {
          if (c.facing[i] > 0.02) { ++front; frontSeen += c.seen[i]; }
          else if (c.facing[i] < -0.05) { ++back; backSeen += c.seen[i]; }
          else { ++rim; rimSeen += c.seen[i]; }
        }
        const char* what = perspective ? "perspective" : "orthographic";
        EXPECT_EQ(frontSeen, front) << what << " view " << view << " offset " << offset;
        EXPECT_EQ(backSeen, 0u) << what << " view " << view << " offset " << offset;
        if (view == 0)
          std::printf("sphere, %s, %+.2f voxel: front %zu/%zu seen, back %zu/%zu seen, rim -0.05<=n.e<=0.02 %zu/%zu seen\n",
                      what, offset, frontSeen, front, backSeen, back, rimSeen, rim);
      }
}

TEST(RayTruthSphere, ToleranceAtTheRim) {
  Session session;
  // The experiment behind kTruthToleranceVoxels: on a convex surface a point
  // is seen exactly when n·e > 0 (analytic normal). Near the rim the
  // trilinear surface of the 8-bit phantom is not quite the sphere and its
  // own wiggles meet the ray: too short a tolerance hides front-facing
  // points by their own surface, too long a one shows back-facing ones.
  const Volume& v = spherePhantom();
  const IsoSurfaceTruth truth(session, v, {0.5}, 2);
  const double radius = analyticShape(PhantomShape::Sphere, 64).radius, voxel = v.meanVoxelInWindow();
  const double bins[] = {0.0, 0.01, 0.02, 0.05, 0.1, 1.01};
  std::printf("sphere, points on it and 0.05 voxel either side, 12 views: front hidden / back seen, by |n.e|\n"
              "  tolerance(vox)   [0,0.01)     [0.01,0.02)   [0.02,0.05)    [0.05,0.1)     [0.1,1]\n");
  for (double tol : {0.0, 0.1, 0.25, 0.5, 1.0}) {
    size_t frontHidden[5] = {}, nFront[5] = {}, backSeen[5] = {}, nBack[5] = {};
    TruthRays rays = defaultTruthRays(v);
    rays.tolerance = tol * voxel;
    for (double offset : {0.0, -0.05, 0.05})
      for (bool perspective : {false, true})
        for (int view = 0; view < 6; ++view) {
          const Camera cam = cameraTowards(v, randomUnit(99, uint64_t(view)), perspective);
          std::vector<Vec3f> pos;
          std::vector<double> facing;
          for (size_t i = 0; i < 4000; ++i) {
            const Vec3d u = randomUnit(5 + uint64_t(view), i), p = Vec3d(0.5) + u * (radius + offset * voxel);
            pos.push_back(Vec3f(p));
            facing.push_back(u.dot(cam.toEye(p)));
          }
          const auto seen = truth.visible(pos, std::vector<uint8_t>(pos.size(), 1), cam, rays, 2);
          for (size_t i = 0; i < pos.size(); ++i) {
            int b = 0;
            while (std::abs(facing[i]) >= bins[b + 1]) ++b;
            if (facing[i] > 0) { ++nFront[b]; frontHidden[b] += !seen[i]; }
            else { ++nBack[b]; backSeen[b] += seen[i]; }
          }
        }
    std::printf("  %14.2f", tol);
    for (int b = 0; b < 5; ++b) std::printf("  %5zu/%-6zu", frontHidden[b] + backSeen[b], nFront[b] + nBack[b]);
    std::printf("   (front hidden:");
    for (int b = 0; b < 5; ++b) std::printf(" %zu", frontHidden[b]);
    std::printf("; back seen:");
    for (int b = 0; b < 5; ++b) std::printf(" %zu", backSeen[b]);
    std::printf(")\n");
    if (tol == kTruthToleranceVoxels) {
      EXPECT_EQ(frontHidden[2] + frontHidden[3] + frontHidden[4], 0u);
      EXPECT_EQ(backSeen[3] + backSeen[4], 0u);
    }
  }
}

TEST(RayTruthSphere, SameAnswerForAnyThreadCount) {
  Session session;
  const Volume& v = spherePhantom();
  const double radius = analyticShape(PhantomShape::Sphere, 64).radius;
  const IsoSurfaceTruth one(session, v, {0.5}, 1), two(session, v, {0.5}, 2);
  EXPECT_EQ(one.triangleCount(), two.triangleCount());
  // Points a quarter voxel either side of the surface, including the rim,
  // so that answers hinge on single triangles and single cells.
  std::vector<Vec3f> pos;
  for (size_t i = 0; i < 20000; ++i)
    pos.push_back(Vec3f(Vec3d(0.5) + randomUnit(3, i) * (radius + (i % 2 ? 0.25 : -0.25) / 63.0)));
  const std::vector<uint8_t> all(pos.size(), 1);
  for (bool perspective : {false, true})
    for (const TruthRays& rays : {meshRays(0.0), defaultTruthRays(v)}) {
      const Camera cam = cameraTowards(v, Vec3d(0.3, -0.8, 0.52).unit(), perspective);
      const auto ref = one.visible(pos, all, cam, rays, 1);
      EXPECT_GT(count(ref), 0u);
      EXPECT_LT(count(ref), pos.size());
      for (int t : {2, 3, 7}) EXPECT_EQ(one.visible(pos, all, cam, rays, t), ref) << t << " threads";
      EXPECT_EQ(two.visible(pos, all, cam, rays, 2), ref) << "BVH built on 2 threads";
    }
}

// A volume of `size`^3 whose voxels hold value(r, h): r their distance from
// the centre in window units, h the voxel spacing.
template <class Value>
Volume radialVolume(size_t size, ScalarType type, const char* source, Value value) {
  VoxelData d;
  d.dims = {size, size, size};
  d.type = type;
  d.source = source;
  d.values.resize(size * size * size);
  const double h = 1.0 / double(size - 1);
  for (size_t k = 0; k < size; ++k)
    for (size_t j = 0; j < size; ++j)
      for (size_t i = 0; i < size; ++i) {
        const Vec3d p(double(i) * h - 0.5, double(j) * h - 0.5, double(k) * h - 0.5);
        d.values[i + size * (j + size * k)] = float(value(p.length(), h));
      }
  return Volume(std::move(d));
}

// A volume of `size`^3 whose value falls linearly from 1 at the centre to 0
// at radius 0.5 (window units), so iso-value x is the sphere of radius
// 0.5 (1 - x).
Volume radialRamp(size_t size) {
  return radialVolume(size, ScalarType::Float32, "radial ramp",
                      [](double r, double) { return std::clamp(1.0 - 2.0 * r, 0.0, 1.0); });
}

TEST(RayTruthNested, InnerSphereNeverSeenThroughTheOuter) {
  Session session;
  const Volume v = radialRamp(64);
  // Float data is normalised over its own range, whose top (the voxel
  // nearest the centre) is a little below 1.
  const double innerIso = v.toNormalised(0.6), outerIso = v.toNormalised(0.3);  // radii 0.2 and 0.35
  const IsoSurfaceTruth inner(session, v, {innerIso}, 1), outer(session, v, {outerIso}, 1), both(session, v, {innerIso, outerIso}, 2);
  EXPECT_GT(inner.triangleCount(), 0u);
  EXPECT_EQ(both.triangleCount(), inner.triangleCount() + outer.triangleCount());
  for (bool perspective : {false, true})
    for (int view = 0; view < 4; ++view) {
      const Camera cam = cameraTowards(v, randomUnit(41, uint64_t(view)), perspective);
      const SphereCase in = sphereCase(both, v, 0.2, cam, 3000, 17);
      EXPECT_EQ(count(in.seen), 0u) << "inner sphere seen, view " << view;
      // Alone, the inner sphere's front is seen: the outer one hides it.
      const SphereCase alone = sphereCase(inner, v, 0.2, cam, 3000, 17);
      size_t front = 0, frontSeen = 0;
      for (size_t i = 0; i < alone.seen.size(); ++i)
        if (alone.facing[i] > 0.05) { ++front; frontSeen += alone.seen[i]; }
      EXPECT_EQ(frontSeen, front);
      // And the outer sphere's front is seen with the inner one inside it.
      const SphereCase out = sphereCase(both, v, 0.35, cam, 3000, 19);
      for (size_t i = 0; i < out.seen.size(); ++i) {
        if (out.facing[i] > 0.05) EXPECT_EQ(out.seen[i], 1) << i;
        if (out.facing[i] < -0.05) EXPECT_EQ(out.seen[i], 0) << i;
      }
    }
}

TEST(RayTruthNested, ShellHidesItsInnerWallFromEveryView) {
  Session session;
  // Material between radius 0.2 and 0.35, one iso-value: the cavity's wall
  // faces inwards and is never seen from outside.
  const Volume v = radialVolume(64, ScalarType::UInt8, "shell", [](double r, double h) {
    const double dist = std::max(r - 0.35, 0.2 - r) / h;  // voxels, negative in the material
    return 255.0 * std::clamp(0.5 - dist / 4.0, 0.0, 1.0);
  });
  const IsoSurfaceTruth truth(session, v, {0.5}, 2);
  for (bool perspective : {false, true})
    for (int view = 0; view < 6; ++view) {
      const Camera cam = cameraTowards(v, randomUnit(43, uint64_t(view)), perspective);
      EXPECT_EQ(count(sphereCase(truth, v, 0.2, cam, 3000, 23).seen), 0u) << view;
      const SphereCase out = sphereCase(truth, v, 0.35, cam, 3000, 29);
      for (size_t i = 0; i < out.seen.size(); ++i)
        if (out.facing[i] > 0.05) EXPECT_EQ(out.seen[i], 1) << i;
    }
}

TEST(RayTruthNearField, SeesAThinSheetBetweenSamples) {
  Session session;
  // A sheet a tenth of a voxel thick (one voxel row above the iso-value,
  // reaching it only within 0.05 voxel of the row) in front of a point, off
  // the sampling grid of any fixed step: the exact bound on each cell finds it.
  const size_t size = 32;
  VoxelData d;
  d.dims = {size, size, size};
  d.type = ScalarType::Float32;
  d.source = "sheet";
  d.values.assign(size * size * size, 0.0f);
  for (size_t k = 0; k < size; ++k)
    for (size_t i = 0; i < size; ++i) d.values[i + size * (20 + size * k)] = 1.0f;
  d.values[0] = -1.0f;  // so that 0..1 is not the whole range and 0.95 stays 0.95 after normalisation
  const Volume v(std::move(d));
  const double iso = v.toNormalised(0.95), voxel = v.meanVoxelInWindow();
  const IsoSurfaceTruth truth(session, v, {iso}, 1);
  // Eye along +y; points in front of and behind the sheet, far from any
  // surface (no own iso-value), with the sheet 2.4 or 10 voxels away: by
  // default both in the near field, with a 4-voxel one the second behind it
  // (the mesh).
  std::vector<Vec3f> pos;
  for (double dy : {-2.437, -10.0, 2.5}) pos.push_back(Vec3f(0.5f, float((20.0 + dy) * voxel), 0.5f));
  const std::vector<uint8_t> all(pos.size(), 1);
  const Camera cam = cameraTowards(v, Vec3d(0, 1, 0), false);
  EXPECT_EQ(truth.visible(pos, all, cam, defaultTruthRays(v), 1), (std::vector<uint8_t>{0, 0, 1}));
  EXPECT_EQ(truth.visible(pos, all, cam, TruthRays{0.25 * voxel, 4 * voxel, 0.5 * voxel}, 1),
            (std::vector<uint8_t>{0, 0, 1}));
  // The mesh has the sheet too, as two faces a tenth of a voxel apart.
  EXPECT_EQ(truth.visible(pos, all, cam, meshRays(0.0), 1), (std::vector<uint8_t>{0, 0, 1}));
}

TEST(RayTruthNearField, SurfacePointsLieJustOutside) {
  Session session;
  const Volume v(makePhantom(PhantomShape::Head, 96));
  const double voxel = v.meanVoxelInWindow();
  for (double raw : {40.0, 150.0}) {
    const double iso = v.toNormalised(raw);
    const IsoSurfaceTruth truth(session, v, {iso}, 1);
    SurfacePoints sp = surfacePoints(v, iso, 2000, 19);
    // ...and a tenth of a voxel inside and outside.
    const size_t n = sp.position.size();
    for (size_t i = 0; i < n; ++i)
      for (double d : {-0.1, 0.1}) sp.position.push_back(Vec3f(Vec3d(sp.position[i]) + sp.normal[i] * (d * voxel)));
    const std::vector<Vec3f> s = truth.rayOrigins(sp.position, 2);
    EXPECT_EQ(truth.rayOrigins(sp.position, 1), s);
    size_t unmoved = 0;
    double worst = 0.0, farthest = 0.0;
    for (size_t i = 0; i < s.size(); ++i) {
      const Vec3d p(sp.position[i]), q(s[i]);
      if (q == p) { ++unmoved; continue; }
      farthest = std::max(farthest, (q - p).length() / voxel);
      // On the surface, to the rounding of the returned floats (the library
      // keeps them in double, just outside).
      const double f = double(v.value(q)) - iso;
      worst = std::max(worst, std::abs(f) / v.gradient(q).length() / voxel);
    }
    std::printf("head iso %.0f: %zu points; surface points %.2g voxel from the surface at worst, moved up to %.2f "
                "voxel, %zu not moved\n", raw, s.size(), worst, farthest, unmoved);
    EXPECT_LT(worst, 1e-3);
    EXPECT_LE(farthest, 0.5 + 1e-6);
    EXPECT_LE(unmoved, s.size() / 100);
  }
}

// ---------------------------------------------------------------------------

TEST(RayTruthInput, NoSurfaceMeansNothingHidden) {
  Session session;
  const Volume& v = spherePhantom();
  for (const std::vector<double>& isos : {std::vector<double>{1.5}, std::vector<double>{}}) {
    const IsoSurfaceTruth truth(session, v, isos, 1);
    EXPECT_EQ(truth.triangleCount(), 0u);
    const std::vector<Vec3f> pos{Vec3f(0.5f, 0.5f, 0.5f), Vec3f(0.1f, 0.2f, 0.3f), Vec3f(0.9f, 0.5f, 0.5f)};
    const std::vector<uint8_t> cand{1, 0, 1};
    for (bool perspective : {false, true})
      EXPECT_EQ(truth.visible(pos, cand, cameraTowards(v, Vec3d(0, -1, 0), perspective), 0.01, 2),
                (std::vector<uint8_t>{1, 0, 1}));
  }
}

TEST(RayTruthInput, NonCandidatesAndBadArguments) {
  Session session;
  const Volume& v = spherePhantom();
  const IsoSurfaceTruth truth(session, v, {0.5}, 1);
  const Camera cam = cameraTowards(v, Vec3d(0, -1, 0), false);
  // Outside the sphere in front of it: seen when asked, 0 when not a candidate.
  const std::vector<Vec3f> pos{Vec3f(0.5f, 0.1f, 0.5f), Vec3f(0.5f, 0.1f, 0.5f)};
  EXPECT_EQ(truth.visible(pos, {1, 0}, cam, 0.0, 1), (std::vector<uint8_t>{1, 0}));
  EXPECT_EQ(truth.visible(pos, {1, 0}, cam, meshRays(0.0), 1), (std::vector<uint8_t>{1, 0}));
  EXPECT_TRUE(truth.visible({}, {}, cam, 0.0, 2).empty());
  test::expectBadInput([&] { truth.visible(pos, {1, 1}, cam, -0.1, 1); }, {"tolerance"});
  test::expectBadInput([&] { truth.visible(pos, {1, 1}, cam, std::nan(""), 1); }, {"tolerance"});
  test::expectBadInput([&] { truth.visible(pos, {1, 1}, cam, TruthRays{0.0, -1.0, 0.0}, 1); }, {"near-field"});
  test::expectBadInput([&] { truth.visible(pos, {1, 1}, cam, TruthRays{0.0, 0.1, std::nan("")}, 1); },
                       {"overlap"});
  test::expectBadInput([&] { IsoSurfaceTruth bad(session, v, {std::nan("")}, 1); }, {"iso-value"});
  try {
    truth.visible(pos, {1}, cam, 0.0, 1);
    ADD_FAILURE() << "mismatched sizes accepted";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Internal);
  }
}

// ---------------------------------------------------------------------------
// Real scans.

struct Scan {
  const char* file;
  double isoRaw;
};

// Volume::value in double precision, as the library classifies: its float
// result rounds away values within an ulp of the iso-value, where with
// integer data and an integer iso-value voxels exactly at the iso-value lie
// (a few 1e-9 above it after normalisation, so inside).
double valueD(const Volume& v, const Vec3d& w) {
  const auto& d = v.dims();
  const Vec3d q = v.windowToIndex(w);
  double f[3];
  size_t c[3];
  for (int a = 0; a < 3; ++a) {
    const double x = std::clamp(q[a], 0.0, double(d[a] - 1));
    c[a] = std::min(size_t(x), d[a] - 2);
    f[a] = x - double(c[a]);
  }
  double sum = 0.0;
  for (int k = 0; k < 8; ++k) {
    double wgt = 1.0;
    size_t idx[3];
    for (int a = 0; a < 3; ++a) {
      const int bit = (k >> a) & 1;
      wgt *= bit ? f[a] : 1.0 - f[a];
      idx[a] = c[a] + size_t(bit);
    }
    sum += wgt * double(v.dense()[idx[0] + d[0] * (idx[1] + d[1] * idx[2])]);
  }
  return sum;
}

// The reference for the experiment behind the defaults, written apart from
// the library's walk: from the library's surface points (rayOrigins), the
// trilinear field sampled every 0.02 voxel along the whole line of sight
// within the box (valueD): hidden when value >= iso at `tolerance` or
// beyond; for a particle left where it was (no surface point), when
// value - iso changes sign. Sampling misses slivers thinner than its step
// that the library's exact bound finds, and never meets the sheets of zero
// thickness that faces between voxels exactly at the iso-value make where
// lower voxels border them on both sides (bonsai: 0.15% of its front-facing
// points are hidden by those); such disagreements count against the library.
std::vector<uint8_t> referenceVisible(const std::vector<Vec3f>& position, const std::vector<Vec3f>& origin,
                                      const Volume& v, double iso, const std::vector<uint8_t>& candidate,
                                      const Camera& cam, double tolerance) {
  const double step = 0.02 * v.meanVoxelInWindow();
  const Vec3d box = v.windowExtent();
  std::vector<uint8_t> out(origin.size(), 0);
  parallelFor(origin.size(), 2, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      if (!candidate[i]) continue;
      const Vec3d s(origin[i]), dir = cam.toEye(s);
      const double far = cam.perspective() ? (cam.eye() - s).length() : std::numeric_limits<double>::infinity();
      const bool moved = origin[i] != position[i], startInside = valueD(v, s) >= iso;
      bool hidden = false;
      for (size_t k = 0; !hidden; ++k) {
        const double t = (moved ? tolerance : 0.0) + double(k) * step;
        const Vec3d q = s + dir * t;
        if (t > far || q[0] < 0 || q[1] < 0 || q[2] < 0 || q[0] > box[0] || q[1] > box[1] || q[2] > box[2]) break;
        hidden = (valueD(v, q) >= iso) != (moved ? false : startInside);
      }
      out[i] = !hidden;
    }
  });
  return out;
}

struct Row {
  const char* label;
  TruthRays rays;
  double offset = 0.0;  // points moved along the outward normal, voxels
};

// The experiment behind the defaults: for front-facing points on the surface
// (n·e > 0, the candidates the cone splatting hands over), how often the
// truth with given settings disagrees with the reference, whose own-surface
// tolerance is the default (so the tolerance rows show how many answers the
// tolerance changes). Returns the total disagreement (%) per row.
std::vector<double> hybridSweep(const char* name, const Volume& v, double iso, const std::vector<Row>& rows) {
  Session session;
  const IsoSurfaceTruth truth(session, v, {iso}, 2);
  const SurfacePoints sp = surfacePoints(v, iso, 20000, 31);
  const std::vector<Vec3f> origin = truth.rayOrigins(sp.position, 2);
  const double voxel = v.meanVoxelInWindow();
  struct Tally { size_t hidden = 0, falseHidden = 0, falseSeen = 0, gFalseHidden = 0, gFalseSeen = 0; };
  std::vector<Tally> tally(rows.size());
  size_t front = 0, grazing = 0, refHidden = 0;
  for (int view = 0; view < 6; ++view) {
    const Camera cam = cameraTowards(v, randomUnit(77, uint64_t(view)), view % 2 == 1);
    std::vector<uint8_t> isFront(sp.position.size());
    std::vector<double> facing(sp.position.size());
    for (size_t i = 0; i < isFront.size(); ++i) {
      facing[i] = sp.normal[i].dot(cam.toEye(Vec3d(sp.position[i])));
      isFront[i] = facing[i] > 0;
      front += isFront[i];
      grazing += isFront[i] && facing[i] < 0.1;
    }
    const auto ref = referenceVisible(sp.position, origin, v, iso, isFront, cam, defaultTruthTolerance(v));
    for (size_t i = 0; i < ref.size(); ++i) refHidden += isFront[i] && !ref[i];
    for (size_t r = 0; r < rows.size(); ++r) {
      std::vector<Vec3f> pos = sp.position;
      if (rows[r].offset != 0.0)
        for (size_t i = 0; i < pos.size(); ++i) pos[i] = Vec3f(Vec3d(pos[i]) + sp.normal[i] * (rows[r].offset * voxel));
      const auto seen = truth.visible(pos, isFront, cam, rows[r].rays, 2);
      for (size_t i = 0; i < seen.size(); ++i) {
        if (!isFront[i]) continue;
        Tally& t = tally[r];
        t.hidden += !seen[i];
        const bool fh = !seen[i] && ref[i], fs = seen[i] && !ref[i];
        t.falseHidden += fh;
        t.falseSeen += fs;
        if (facing[i] < 0.1) { t.gFalseHidden += fh; t.gFalseSeen += fs; }
      }
    }
  }
  auto pc = [](size_t a, size_t b) { return b ? 100.0 * double(a) / double(b) : 0.0; };
  std::printf("%s: %zu points x 6 views (3 orthographic, 3 perspective), %zu front-facing "
              "(%.1f%% hidden by the reference); %% of them:\n",
              name, sp.position.size(), front, pc(refHidden, front));
  std::printf("  %-34s hidden  f-hidden  f-seen   total | grazing n.e<0.1 (%zu): f-hidden f-seen\n", "", grazing);
  std::vector<double> total;
  for (size_t r = 0; r < rows.size(); ++r) {
    const Tally& t = tally[r];
    total.push_back(pc(t.falseHidden + t.falseSeen, front));
    std::printf("  %-34s %6.2f  %8.3f  %6.3f  %6.3f | %8.3f %7.3f\n", rows[r].label, pc(t.hidden, front),
                pc(t.falseHidden, front), pc(t.falseSeen, front), total.back(), pc(t.gFalseHidden, grazing),
                pc(t.gFalseSeen, grazing));
  }
  return total;
}

TEST(RayTruthHybrid, Sweep) {
  Session session;
  auto check = [&](const char* name, const Volume& v, double iso) {
    const double voxel = v.meanVoxelInWindow();
    const TruthRays def = defaultTruthRays(v);
    auto hybrid = [&](double tol, double nearField, double overlap) {
      return TruthRays{tol * voxel, nearField * voxel, overlap * voxel};
    };
    const double T = kTruthToleranceVoxels, O = kTruthOverlapVoxels;
    const TruthRays whole = hybrid(T, std::numeric_limits<double>::infinity(), O);
    std::vector<Row> rows{
        {"whole line of sight (--truth trilinear)", whole},
        {"defaults (16 voxels, then mesh)", def},
        {"mesh only from 1 voxel (before)", meshRays(voxel)},
        {"near field 2 voxels, then mesh", hybrid(T, 2, O)},
        {"near field 4 voxels, then mesh", hybrid(T, 4, O)},
        {"near field 16 voxels, then mesh", hybrid(T, 16, O)},
        {"near field 64 voxels, then mesh", hybrid(T, 64, O)},
        {"near field 4, overlap 0", hybrid(T, 4, 0)},
        {"near field 4, overlap 1 voxel", hybrid(T, 4, 1)},
        {"tolerance 0.1 voxel", hybrid(0.1, std::numeric_limits<double>::infinity(), O)},
        {"tolerance 0.5 voxel", hybrid(0.5, std::numeric_limits<double>::infinity(), O)},
        {"whole line, points 0.05 voxel inside", whole, -0.05},
        {"whole line, points 0.05 voxel outside", whole, 0.05},
    };
    const std::vector<double> total = hybridSweep(name, v, iso, rows);
    // The whole-line march agrees with the reference to a quarter of a
    // percent, and moving the points a twentieth of a voxel off their
    // surface changes fewer than half a percent of the answers; the
    // defaults, where Embree takes over after 16 voxels, to a percent and a
    // quarter (the mesh's own misses near silhouettes and specks).
    EXPECT_LT(total[0], 0.25) << name;
    EXPECT_LT(total[1], 1.25) << name;
    EXPECT_LT(total[rows.size() - 2], 0.5) << name;
    EXPECT_LT(total[rows.size() - 1], 0.5) << name;
    // The mesh alone (the truth before the near field) is far off.
    EXPECT_GT(total[2], 4.0 * total[0]) << name;
  };
  const Volume head(makePhantom(PhantomShape::Head, 128));
  check("head phantom 128, skin (raw 40)", head, head.toNormalised(40));
  check("head phantom 128, bone (raw 150)", head, head.toNormalised(150));
  for (const Scan& s : {Scan{"bonsai.vti", 50}, Scan{"LIDC2.mha", 180}}) {
    const std::string path = test::sharedData(s.file);
    if (path.empty()) {
      std::printf("%s absent from %s: its sweep is skipped\n", s.file, VF_SHARED_DATA);
      continue;
    }
    const Volume v(loadVoxelData(path));
    check(s.file, v, v.toNormalised(s.isoRaw));
  }
}

}  // namespace
}  // namespace vf
