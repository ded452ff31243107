// Phantoms: argument checking, determinism, tissue values at known points of
// the head, and that the analytic shapes' 127.5 iso-surface lies on the
// analytic surface (measured along rays with trilinear interpolation).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "test_support.h"
#include "volume/phantom.h"

namespace vf {
namespace {

using Vec3d = openvdb::math::Vec3d;

float voxel(const VoxelData& v, int i, int j, int k) {
  const size_t n = v.dims[0];
  return v.values[(size_t(k) * n + size_t(j)) * n + size_t(i)];
}

// Trilinear sample at a continuous index position (inside the volume).
double sample(const VoxelData& v, const Vec3d& x) {
  const int i = int(std::floor(x[0])), j = int(std::floor(x[1])), k = int(std::floor(x[2]));
  const double fx = x[0] - i, fy = x[1] - j, fz = x[2] - k;
  double r = 0.0;
  for (int c = 0; c < 8; ++c) {
    const int di = c & 1, dj = (c >> 1) & 1, dk = (c >> 2) & 1;
    const double w = (di ? fx : 1 - fx) * (dj ? fy : 1 - fy) * (dk ? fz : 1 - fz);
    if (w > 0.0) r += w * voxel(v, i + di, j + dj, k + dk);
  }
  return r;
}

// First point along from + t * dir (index units) where the interpolated value
// falls through `iso`, located by linear interpolation between samples.
Vec3d crossing(const VoxelData& v, const Vec3d& from, const Vec3d& dir, double iso) {
  const double step = 0.05;
  double prev = sample(v, from);
  for (double t = step; t < double(v.dims[0]); t += step) {
    const double cur = sample(v, from + dir * t);
    if (prev >= iso && cur < iso)
      return from + dir * (t - step + step * (prev - iso) / (prev - cur));
    prev = cur;
  }
  ADD_FAILURE() << "no crossing found";
  return from;
}

// A position in the head's own units (-1..1 across the volume) as the nearest
// voxel.
float headAt(const VoxelData& v, double x, double y, double z) {
  const double s = 0.5 * double(v.dims[0] - 1);
  return voxel(v, int(std::lround((x + 1) * s)), int(std::lround((y + 1) * s)),
               int(std::lround((z + 1) * s)));
}

const VoxelData& head128() {
  static const VoxelData head = makePhantom(PhantomShape::Head, 128);
  return head;
}

TEST(Phantom, ParsesShapeNames) {
  EXPECT_EQ(parsePhantomShape("head"), PhantomShape::Head);
  EXPECT_EQ(parsePhantomShape("Sphere"), PhantomShape::Sphere);
  EXPECT_EQ(parsePhantomShape("cylinder"), PhantomShape::Cylinder);
  EXPECT_EQ(parsePhantomShape("TORUS"), PhantomShape::Torus);
  EXPECT_EQ(parsePhantomShape("box"), PhantomShape::Box);
  test::expectBadInput([] { parsePhantomShape("blob"); },
                       {"blob", "head, head-labels, sphere, cylinder, torus, box"});
}

TEST(Phantom, RejectsSizesOutOfRange) {
  test::expectBadInput([] { makePhantom(PhantomShape::Head, 8); }, {"8", "16..1024"});
  test::expectBadInput([] { makePhantom(PhantomShape::Sphere, 1025); }, {"1025", "16..1024"});
  test::expectBadInput([] { analyticShape(PhantomShape::Head, 64); }, {"head", "analytic"});
}

TEST(Phantom, IsAUInt8Volume) {
  const VoxelData v = makePhantom(PhantomShape::Head, 16);
  EXPECT_EQ(v.dims, (std::array<size_t, 3>{16, 16, 16}));
  EXPECT_EQ(v.values.size(), size_t(16 * 16 * 16));
  EXPECT_EQ(v.type, ScalarType::UInt8);
  EXPECT_EQ(v.spacing, Vec3d(1.0));
  EXPECT_EQ(v.source, "phantom:head");
  EXPECT_EQ(v.formatRange[0], 0.0);
  EXPECT_EQ(v.formatRange[1], 255.0);
  for (float x : v.values) {
    ASSERT_EQ(x, std::floor(x));
    ASSERT_GE(x, 0.0f);
    ASSERT_LE(x, 255.0f);
  }
  EXPECT_EQ(makePhantom(PhantomShape::Torus, 16).source, "phantom:torus");
}

TEST(Phantom, SameSeedSameBytesOtherSeedOtherNoise) {
  const VoxelData a = makePhantom(PhantomShape::Head, 40, 7);
  const VoxelData b = makePhantom(PhantomShape::Head, 40, 7);
  const VoxelData c = makePhantom(PhantomShape::Head, 40, 8);
  EXPECT_EQ(a.values, b.values);
  size_t differing = 0;
  double sumAbs = 0.0;
  for (size_t i = 0; i < a.values.size(); ++i) {
    differing += a.values[i] != c.values[i];
    sumAbs += std::abs(a.values[i] - c.values[i]);
  }
  // Only the noise changes: most voxels differ, by a few grey levels.
  EXPECT_GT(differing, a.values.size() / 2);
  EXPECT_LT(sumAbs / double(a.values.size()), 5.0);
}

// Guards portability: these bytes must come out the same on every machine and
// thread count. Update the constant only when the phantom changes on purpose.
uint64_t byteHash(const VoxelData& v) {
  uint64_t hash = 1469598103934665603ull;  // FNV-1a over the byte values
  for (float x : v.values) hash = (hash ^ uint64_t(x)) * 1099511628211ull;
  return hash;
}

TEST(Phantom, BytesMatchTheReference) {
  EXPECT_EQ(byteHash(makePhantom(PhantomShape::Head, 32, 1)), 1784018650815428497ull);
  EXPECT_EQ(byteHash(makePhantom(PhantomShape::Torus, 32)), 4440922449595639819ull);
}

TEST(Phantom, AnalyticShapesIgnoreTheSeed) {
  EXPECT_EQ(makePhantom(PhantomShape::Sphere, 24, 1).values,
            makePhantom(PhantomShape::Sphere, 24, 99).values);
}

TEST(Phantom, HeadTissuesAtKnownPoints) {
  const VoxelData& v = head128();
  EXPECT_LE(headAt(v, -0.95, -0.95, 0.95), 15.0f) << "corner is air";
  EXPECT_LE(headAt(v, 0.0, -0.95, 0.6), 15.0f) << "in front of the forehead is air";
  EXPECT_NEAR(headAt(v, 0.0, 0.08, 0.22), 104.0f, 12.0f) << "centre of the brain";
  EXPECT_NEAR(headAt(v, 0.0, 0.55, 0.3), 114.0f, 12.0f) << "cortex at the back";
  EXPECT_GT(headAt(v, 0.0, 0.725, 0.22), 180.0f) << "occipital skull";
  EXPECT_GT(headAt(v, 0.0, 0.08, 0.77), 180.0f) << "skull at the crown";
  EXPECT_NEAR(headAt(v, 0.0, 0.795, 0.22), 80.0f, 12.0f) << "scalp at the back";
  EXPECT_LE(headAt(v, 0.0, -0.53, 0.16), 20.0f) << "frontal sinus is air";
  EXPECT_NEAR(headAt(v, 0.2, 0.16, -0.70), 80.0f, 12.0f) << "neck soft tissue";
  EXPECT_GT(headAt(v, 0.0, 0.24, -0.70), 180.0f) << "cervical vertebra";
}

TEST(Phantom, HeadVesselIsBrighterThanBrain) {
  // The midline artery passes through its Bezier midpoint (0, -0.1125, 0.46).
  const VoxelData& v = head128();
  float best = 0.0f;
  for (double dy = -0.02; dy <= 0.02; dy += 0.01)
    for (double dz = -0.02; dz <= 0.02; dz += 0.01)
      best = std::max(best, headAt(v, 0.0, -0.1125 + dy, 0.46 + dz));
  EXPECT_GT(best, 155.0f);
  EXPECT_LT(best, 190.0f);
}

TEST(Phantom, HeadNoiseIsMild) {
  // The deep brain is uniform but for noise.
  const VoxelData& v = head128();
  const int c = int(std::lround((0.08 + 1) * 63.5)), cz = int(std::lround((0.22 + 1) * 63.5));
  double sum = 0, sum2 = 0;
  int count = 0;
  for (int k = cz - 4; k <= cz + 4; ++k)
    for (int j = c - 4; j <= c + 4; ++j)
      for (int i = 60; i <= 67; ++i) {
        const double x = voxel(v, i, j, k);
        sum += x;
        sum2 += x * x;
        ++count;
      }
  const double mean = sum / count, sigma = std::sqrt(sum2 / count - mean * mean);
  EXPECT_NEAR(mean, 104.0, 2.0);
  EXPECT_GT(sigma, 2.0);
  EXPECT_LT(sigma, 3.2);
}

// Bone voxels along a ray from the cranium centre.
int boneRun(const VoxelData& v, const Vec3d& dir) {
  int bone = 0;
  for (double t = 0.3; t < 0.9; t += 0.0025) {
    const Vec3d p = Vec3d(0.0, 0.08, 0.22) + dir * t;
    bone += headAt(v, p[0], p[1], p[2]) > 150.0f;
  }
  return bone;
}

TEST(Phantom, SkullIsThickerAtBackAndForeheadThanTemples) {
  const VoxelData& v = head128();
  const int back = boneRun(v, {0.0, 1.0, 0.0});
  const int temple = boneRun(v, {1.0, 0.0, 0.0});
  const int forehead = boneRun(v, Vec3d(0.0, -1.0, 0.5).unit());
  EXPECT_GT(temple, 0);
  EXPECT_GT(back, 2 * temple) << "back " << back << " temple " << temple;
  EXPECT_GT(forehead, temple) << "forehead " << forehead << " temple " << temple;
}

TEST(Phantom, HeadHasAFaceAtMinusY) {
  // At the midline, the skin reaches furthest forward at nose height.
  const VoxelData& v = head128();
  const int n = 128, mid = n / 2;
  int noseJ = n, noseK = 0, foreheadJ = n;
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      if (voxel(v, mid, j, k) > 42.0f) {
        if (j < noseJ) { noseJ = j; noseK = k; }
        if (k == int(0.75 * n) && j < foreheadJ) foreheadJ = j;
        break;
      }
  const double noseZ = 2.0 * noseK / (n - 1) - 1.0;
  EXPECT_GT(noseZ, -0.4);
  EXPECT_LT(noseZ, 0.05);
  EXPECT_LT(noseJ + 4, foreheadJ) << "the nose stands proud of the forehead";
  // The head is mirror-symmetric in x.
  EXPECT_NEAR(headAt(v, 0.3, 0.0, 0.3), headAt(v, -0.3, 0.0, 0.3), 20.0f);
}

void expectIsoOnSurface(PhantomShape shape, int size, const Vec3d& fromWindow,
                        const Vec3d& dir) {
  const VoxelData v = makePhantom(shape, size);
  const AnalyticShape g = analyticShape(shape, size);
  const double scale = double(size - 1);
  const Vec3d hit = crossing(v, fromWindow * scale, dir.unit(), 127.5);
  EXPECT_LT(std::abs(analyticSignedDistance(shape, g, hit / scale)) * scale, 0.1)
      << phantomShapeName(shape) << " from " << fromWindow << " along " << dir;
}

TEST(Phantom, SphereIsoSurfaceIsTheAnalyticSphere) {
  const AnalyticShape g = analyticShape(PhantomShape::Sphere, 64);
  EXPECT_EQ(g.radius, 0.35);
  for (const Vec3d& d : {Vec3d(1, 0, 0), Vec3d(0, -1, 0), Vec3d(0, 0, 1), Vec3d(1, 1, 1),
                         Vec3d(-0.3, 0.7, -0.2), Vec3d(0.9, -0.1, 0.4)})
    expectIsoOnSurface(PhantomShape::Sphere, 64, g.centre, d);
  const VoxelData v = makePhantom(PhantomShape::Sphere, 64);
  const Vec3d hit = crossing(v, g.centre * 63.0, Vec3d(1, 2, 2).unit(), 127.5);
  EXPECT_NEAR((hit - g.centre * 63.0).length(), 0.35 * 63.0, 0.1);
}

TEST(Phantom, CylinderIsoSurfaceIsTheAnalyticCylinder) {
  for (double z : {0.1, 0.5, 0.93})
    for (const Vec3d& d : {Vec3d(1, 0, 0), Vec3d(-1, 1, 0), Vec3d(0.2, -0.9, 0)})
      expectIsoOnSurface(PhantomShape::Cylinder, 48, Vec3d(0.5, 0.5, z), d);
  // It runs through the volume: every slice is the same.
  const VoxelData v = makePhantom(PhantomShape::Cylinder, 48);
  for (int j = 0; j < 48; ++j)
    for (int i = 0; i < 48; ++i) ASSERT_EQ(voxel(v, i, j, 0), voxel(v, i, j, 47));
  EXPECT_EQ(voxel(v, 24, 24, 10), 255.0f);
  EXPECT_EQ(voxel(v, 0, 0, 10), 0.0f);
}

TEST(Phantom, TorusIsoSurfaceIsTheAnalyticTorus) {
  const AnalyticShape g = analyticShape(PhantomShape::Torus, 64);
  EXPECT_EQ(g.majorRadius, 0.28);
  EXPECT_EQ(g.radius, 0.12);
  // Rays leave the tube's centre circle in its (radial, z) plane.
  for (double phi : {0.0, 1.0, 2.5, 4.0})
    for (double theta : {0.0, 0.8, 1.6, 3.14159, 4.0}) {
      const Vec3d radial(std::cos(phi), std::sin(phi), 0.0);
      const Vec3d from = g.centre + radial * g.majorRadius;
      const Vec3d dir = radial * std::cos(theta) + Vec3d(0, 0, std::sin(theta));
      expectIsoOnSurface(PhantomShape::Torus, 64, from, dir);
    }
}

TEST(Phantom, BoxHasFlatFacesAlongTheGridAndRoundedEdges) {
  const AnalyticShape g = analyticShape(PhantomShape::Box, 96);
  EXPECT_EQ(g.majorRadius, 0.3125);
  EXPECT_EQ(g.radius, 0.08);
  // Faces, edges and corners, from the centre.
  for (const Vec3d& d : {Vec3d(1, 0, 0), Vec3d(0, -1, 0), Vec3d(0, 0, 1), Vec3d(1, 0.3, 0), Vec3d(1, 1, 0),
                         Vec3d(1, 1, 1), Vec3d(-0.7, 0.9, 0.2)})
    expectIsoOnSurface(PhantomShape::Box, 96, g.centre, d);
  EXPECT_NEAR(analyticSignedDistance(PhantomShape::Box, g, Vec3d(0.5 + 0.3125, 0.55, 0.45)), 0.0, 1e-12);
  // The corner is a sphere of the rounding radius around the inner box's corner.
  const double inner = 0.3125 - 0.08;
  const Vec3d corner = g.centre + Vec3d(inner) + Vec3d(1, 1, 1).unit() * 0.08;
  EXPECT_NEAR(analyticSignedDistance(PhantomShape::Box, g, corner), 0.0, 1e-12);
  // A face is flat along the grid: one voxel plane of constant values.
  const VoxelData v = makePhantom(PhantomShape::Box, 96);
  for (int j = 30; j < 66; ++j)
    for (int k = 30; k < 66; ++k) ASSERT_EQ(voxel(v, 78, j, k), voxel(v, 78, 48, 48));
  auto k = principalCurvatures(PhantomShape::Box, g, Vec3d(0.9, 0.5, 0.5));
  EXPECT_EQ(k[0], 0.0);
  EXPECT_EQ(k[1], 0.0);
  k = principalCurvatures(PhantomShape::Box, g, Vec3d(0.9, 0.9, 0.5));
  EXPECT_DOUBLE_EQ(k[0], 1.0 / 0.08);
  EXPECT_EQ(k[1], 0.0);
  k = principalCurvatures(PhantomShape::Box, g, Vec3d(0.9, 0.9, 0.9));
  EXPECT_DOUBLE_EQ(k[1], 1.0 / 0.08);
}

TEST(Phantom, PrincipalCurvaturesOfTheAnalyticShapes) {
  const AnalyticShape s = analyticShape(PhantomShape::Sphere, 64);
  auto k = principalCurvatures(PhantomShape::Sphere, s, Vec3d(0.9, 0.5, 0.5));
  EXPECT_DOUBLE_EQ(k[0], 1.0 / 0.35);
  EXPECT_DOUBLE_EQ(k[1], 1.0 / 0.35);

  const AnalyticShape c = analyticShape(PhantomShape::Cylinder, 64);
  k = principalCurvatures(PhantomShape::Cylinder, c, Vec3d(0.1, 0.5, 0.2));
  EXPECT_DOUBLE_EQ(k[0], 1.0 / 0.3);
  EXPECT_DOUBLE_EQ(k[1], 0.0);

  const AnalyticShape t = analyticShape(PhantomShape::Torus, 64);
  const double R = t.majorRadius, r = t.radius;
  k = principalCurvatures(PhantomShape::Torus, t, Vec3d(0.5 + R + r, 0.5, 0.5));
  EXPECT_DOUBLE_EQ(k[0], 1.0 / r);
  EXPECT_NEAR(k[1], 1.0 / (R + r), 1e-12) << "outer equator";
  k = principalCurvatures(PhantomShape::Torus, t, Vec3d(0.5, 0.5 - (R - r), 0.5));
  EXPECT_NEAR(k[1], -1.0 / (R - r), 1e-12) << "inner equator is saddle-shaped";
  k = principalCurvatures(PhantomShape::Torus, t, Vec3d(0.5 + R, 0.5, 0.5 + r));
  EXPECT_NEAR(k[1], 0.0, 1e-12) << "top of the tube";
  // Distances agree with the geometry.
  EXPECT_NEAR(analyticSignedDistance(PhantomShape::Torus, t, Vec3d(0.5 + R, 0.5, 0.5)), -r, 1e-12);
  EXPECT_NEAR(analyticSignedDistance(PhantomShape::Sphere, s, Vec3d(0.5, 0.5, 1.0)), 0.15, 1e-12);
}

}  // namespace
}  // namespace vf
