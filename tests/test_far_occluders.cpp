// Issue 21 §5: a surface with no flies of its own still hides what lies
// behind it, however far away it is, and the block ranges that keep the long
// walk cheap never change its answer.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "anatomy_support.h"
#include "test_support.h"
#include "view/cell_ranges.h"
#include "view/shell_depth.h"
#include "view/trilinear_ray.h"
#include "view/view.h"
#include "view/visibility.h"
#include "volume/volume.h"

using namespace vf;

namespace {

// A sphere of radius 10 voxels at (32, 44, 32) in a 64³ box and, 30 voxels
// in front of it as seen from azimuth 0 (the eye at −y), a sheet one voxel
// thick: the shape of the bonsai's pot bottom seen from below.
Volume sphereBehindSheet() {
  VoxelData d;
  d.dims = {64, 64, 64};
  d.values.resize(d.voxelCount());
  const Vec3d c(32, 44, 32);
  for (size_t k = 0; k < 64; ++k)
    for (size_t j = 0; j < 64; ++j)
      for (size_t i = 0; i < 64; ++i) {
        double v = test::sphereField(Vec3d(double(i), double(j), double(k)), c, 10.0) / 255.0;
        if (j == 3 && i >= 8 && i <= 56 && k >= 8 && k <= 56) v = 1.0;
        d.values[i + 64 * (j + 64 * k)] = float(v);
      }
  d.formatRange = {0.0, 1.0};
  return Volume(std::move(d));
}

// Flies on the sphere only (a Fibonacci spiral), normals outwards.
Swarm sphereFlies(const Volume& vol, size_t n) {
  Swarm s;
  s.isoNormalised = 0.5;
  const double golden = M_PI * (3.0 - std::sqrt(5.0));
  for (size_t i = 0; i < n; ++i) {
    const double z = 1.0 - 2.0 * (double(i) + 0.5) / double(n), r = std::sqrt(1.0 - z * z);
    const Vec3d dir(r * std::cos(golden * double(i)), r * std::sin(golden * double(i)), z);
    s.add(Vec3f(vol.indexToWindow(Vec3d(32, 44, 32) + dir * 10.0)), Vec3f(dir), 0.0f);
  }
  return s;
}

}  // namespace

TEST(FarOccluders, ASheetWithoutFliesHidesWhatLiesFarBehindIt) {
  const Volume vol = sphereBehindSheet();
  const Swarm flies = sphereFlies(vol, 6000);
  FilterSettings f;
  f.enabled = true;
  CameraSettings cs;
  Page page;
  page.width = page.height = 200;
  auto seen = [&](double azimuth, double nearField) {
    cs.azimuthDeg = azimuth;
    f.nearField = nearField;
    const View view = makeView("v", cs, page, vol);
    return test::seenFraction(computeVisibility({&flies}, {f}, view, BufferSettings{}, 2, &vol).labels[0]);
  };
  const double bounded = seen(0, 24), whole = seen(0, -1), side = seen(90, -1);
  std::printf("sphere behind a fly-less sheet 30 voxels away: seen %.3f with a 24-voxel walk, %.4f walking to the "
              "eye; %.3f from the side\n", bounded, whole, side);
  EXPECT_GT(bounded, 0.9) << "a 24-voxel walk stops short of the sheet and cones need flies on it";
  EXPECT_EQ(whole, 0.0) << "the whole line of sight meets the sheet";
  EXPECT_GT(side, 0.9) << "from the side nothing is in the way";
}

namespace {

// Noisy data with specks of 2×2×2 voxels barely above the top iso-value
// (0.7), `density` of them, on a background just under the lowest (0.3),
// and a blob: what the ranges must not skip, and thin enough that a range
// off by a little would. Sparse specks leave room for long leaps.
Volume speckledBlob(const std::array<size_t, 3>& dims, double density, unsigned seed) {
  VoxelData d;
  d.dims = dims;
  d.spacing = {1.0, 1.2, 1.5};
  d.values.resize(d.voxelCount());
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> noise(0.0f, 1.0f);
  const size_t sx = dims[0] / 2 + 1, sy = dims[1] / 2 + 1, sz = dims[2] / 2 + 1;
  std::vector<uint8_t> speck(sx * sy * sz);
  for (auto& x : speck) x = noise(rng) < density;
  const Vec3d centre(double(dims[0]) / 2, double(dims[1]) / 2, double(dims[2]) / 2);
  for (size_t k = 0; k < dims[2]; ++k)
    for (size_t j = 0; j < dims[1]; ++j)
      for (size_t i = 0; i < dims[0]; ++i) {
        const double blob = test::sphereField(Vec3d(double(i), double(j), double(k)), centre, 9.0) / 255;
        const float other = speck[i / 2 + sx * (j / 2 + sy * (k / 2))] ? 0.71f : 0.28f * noise(rng);
        d.values[i + dims[0] * (j + dims[1] * k)] = float(std::max<double>(blob, other));
      }
  d.formatRange = {0.0, 1.0};
  return Volume(std::move(d));
}

// Walks from random points of the volume, with and without the ranges (and
// their leaps over clear cubes of blocks and unread cells), for
// orthographic and perspective cameras and two sets of iso-values; returns
// how many walks met a surface.
size_t expectRangesKeepTheWalk(const Volume& vol, unsigned seed) {
  const CellRanges ranges(vol, 2);
  std::mt19937 rng(seed);
  std::vector<Vec3f> pos;
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vec3d extent = vol.windowExtent();
  for (int i = 0; i < 4000; ++i) {
    const Vec3d q(u(rng), u(rng), u(rng));
    pos.emplace_back(Vec3f(Vec3d(q[0] * extent[0], q[1] * extent[1], q[2] * extent[2])));
  }
  const std::vector<uint8_t> all(pos.size(), 1);
  size_t hidden = 0;
  for (bool perspective : {false, true})
    for (double az : {0.0, 137.0, 250.0}) {
      CameraSettings cs;
      cs.azimuthDeg = az;
      cs.elevationDeg = az / 5 - 20;
      cs.perspective = perspective;
      const Camera cam(cs, extent, 200, 200);
      // {0.1}: the background's noise crosses it everywhere, a shell too big to keep.
      for (const std::vector<double>& iso :
           {std::vector<double>{0.5}, std::vector<double>{0.3, 0.7}, std::vector<double>{0.1}}) {
        const double inf = std::numeric_limits<double>::infinity();
        const auto plain = nearFieldHidden(vol, iso, pos, all, cam, inf, 0.25, 2);
        const auto fast = nearFieldHidden(vol, iso, pos, all, cam, inf, 0.25, 2, nullptr, &ranges);
        EXPECT_EQ(plain, fast) << "azimuth " << az << (perspective ? " perspective" : "");
        for (uint8_t h : plain) hidden += h;
      }
    }
  return hidden;
}

}  // namespace

// The block ranges only skip what no surface crosses: the answers with and
// without them are the same, fly for fly, on dense specks (blocks kept
// nearly everywhere) and on sparse ones (long leaps).
TEST(FarOccluders, BlockRangesNeverChangeTheWalk) {
  const size_t dense = expectRangesKeepTheWalk(speckledBlob({41, 37, 29}, 0.03, 7), 7);
  EXPECT_GT(dense, 4000u) << "the walks should meet surfaces often enough to mean something";
  EXPECT_LT(dense, 4000u * 18 - 4000u);
  const Volume sparse = speckledBlob({120, 97, 88}, 0.0004, 11);
  const size_t few = expectRangesKeepTheWalk(sparse, 11);
  EXPECT_GT(few, 500u);
  EXPECT_LT(few, 4000u * 18 - 4000u);
  // The sparse one must really have room to leap.
  const CellRanges ranges(sparse, 2);
  const auto below = ranges.below(sparse, 0.3);
  EXPECT_GE(*std::max_element(below->clearance.begin(), below->clearance.end()), 3);
  EXPECT_TRUE(ranges.shell(sparse, {0.3, 0.7})->complete);
  EXPECT_FALSE(ranges.shell(sparse, {0.1})->complete) << "a shell of noise is not kept";
}

// The chamfer distance is the chessboard distance to the nearest obstacle.
TEST(FarOccluders, ClearanceIsTheChessboardDistance) {
  const std::array<size_t, 3> n{13, 9, 11};
  std::mt19937 rng(3);
  std::vector<uint8_t> obstacle(n[0] * n[1] * n[2]);
  for (auto& o : obstacle) o = rng() % 97 == 0;
  const auto d = chessboardDistance(obstacle, n);
  for (size_t g = 0; g < d.size(); ++g) {
    const long x = long(g % n[0]), y = long(g / n[0] % n[1]), z = long(g / (n[0] * n[1]));
    long best = 255;
    for (size_t h = 0; h < d.size(); ++h)
      if (obstacle[h]) {
        const long a = long(h % n[0]), b = long(h / n[0] % n[1]), c = long(h / (n[0] * n[1]));
        best = std::min(best, std::max({std::abs(a - x), std::abs(b - y), std::abs(c - z)}));
      }
    ASSERT_EQ(long(d[g]), best) << "at " << x << "," << y << "," << z;
  }
  EXPECT_EQ(chessboardDistance(std::vector<uint8_t>(8, 0), {2, 2, 2}), std::vector<uint8_t>(8, 255));
}

// The walk's cubic tools against dense sampling: cubicRange holds every
// sample, and cubicSurelyBelow (which lets a walk skip the exact range)
// never says "below" for a cubic that reaches the level, yet says it for
// most cubics that stay clearly below.
TEST(FarOccluders, CubicBoundsHoldTheCubic) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> coef(-1.0, 1.0), len(0.0, 1.8);
  size_t clear = 0, settled = 0;
  for (int n = 0; n < 20000; ++n) {
    const double c[4] = {coef(rng), coef(rng), coef(rng) * (n % 3 == 0 ? 0.0 : 1.0), coef(rng) * (n % 5 == 0 ? 0.0 : 1.0)};
    const double lo = len(rng) * 0.3, hi = lo + len(rng);
    double mn, mx, smax = -1e300;
    TrilinearField::cubicRange(c, lo, hi, mn, mx);
    for (int k = 0; k <= 400; ++k) {
      const double x = lo + (hi - lo) * k / 400.0, f = ((c[3] * x + c[2]) * x + c[1]) * x + c[0];
      ASSERT_GE(f, mn - 1e-12);
      ASSERT_LE(f, mx + 1e-12);
      smax = std::max(smax, f);
    }
    ASSERT_LE(mx, smax + 1e-4) << "the range is the cubic's, not a loose bound";
    for (double level : {smax + 1e-9, smax + 0.05, smax + 0.3, smax - 1e-9}) {
      const bool below = TrilinearField::cubicSurelyBelow(c, lo, hi, level);
      if (smax >= level) ASSERT_FALSE(below) << "a cubic reaching " << level;
      if (level == smax + 0.3) {
        ++clear;
        settled += below;
      }
    }
  }
  EXPECT_GT(settled, clear / 2) << "the bound should settle most cubics that stay well below";
}

// The shell's depth grid is built in parts, each in the window its cells
// project to: it must be the same grid for any number of parts, on a volume
// whose surfaces cross every slab.
TEST(FarOccluders, ShellDepthIsTheSameForAnyThreadCount) {
  const Volume vol = speckledBlob({61, 47, 53}, 0.01, 3);
  const CellRanges ranges(vol, 2);
  const auto shell = ranges.shell(vol, {0.5});
  ASSERT_TRUE(shell->complete);
  ASSERT_GT(shell->cells.size(), 1000u);
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const Vec3d extent = vol.windowExtent();
  for (bool perspective : {false, true})
    for (double az : {20.0, 200.0}) {
      CameraSettings cs;
      cs.azimuthDeg = az;
      cs.elevationDeg = 35;
      cs.perspective = perspective;
      const Camera cam(cs, extent, 200, 200);
      const ShellDepth one(*shell, vol, cam, 1);
      for (int threads : {2, 3, 7}) {
        const ShellDepth many(*shell, vol, cam, threads);
        for (int i = 0; i < 3000; ++i) {
          const Vec3d p(u(rng) * extent[0], u(rng) * extent[1], u(rng) * extent[2]);
          ASSERT_EQ(one.reach(p), many.reach(p)) << threads << " threads, azimuth " << az;
        }
      }
    }
}
