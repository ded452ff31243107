// The neighbour structure: forEachNear visits exactly the flies in the 27
// cells around a point, each once, for random clouds, thin sheets and
// degenerate inputs; the layout is independent of the thread count.
#include <set>

#include "core/random.h"
#include "particles/cell_grid.h"
#include "test_support.h"

using namespace vf;

namespace {
std::vector<Vec3f> cloud(size_t n, uint64_t seed, float flatten = 1.0f) {
  std::vector<Vec3f> p(n);
  for (size_t i = 0; i < n; ++i)
    p[i] = Vec3f(float(uniform01(seed, 1, 3 * i)), float(uniform01(seed, 1, 3 * i + 1)),
                 flatten * float(uniform01(seed, 1, 3 * i + 2)));
  return p;
}

void expectExact(const std::vector<Vec3f>& pts, float cell) {
  CellGrid g;
  g.build(pts, cell, 2);
  for (size_t q = 0; q < pts.size(); q += 7) {
    const auto c = g.cellOf(pts[q]);
    std::multiset<uint32_t> got, want;
    g.forEachNear(pts[q], [&](uint32_t j, const Vec3f& p) {
      got.insert(j);
      EXPECT_EQ(p, pts[j]);
    });
    for (size_t j = 0; j < pts.size(); ++j) {
      const auto d = g.cellOf(pts[j]);
      if (std::abs(d[0] - c[0]) <= 1 && std::abs(d[1] - c[1]) <= 1 && std::abs(d[2] - c[2]) <= 1)
        want.insert(uint32_t(j));
    }
    ASSERT_EQ(got, want) << "query " << q;
  }
}
}  // namespace

TEST(CellGrid, VisitsExactlyTheTwentySevenCells) {
  expectExact(cloud(3000, 1), 0.07f);
  expectExact(cloud(3000, 2, 0.01f), 0.05f);  // a thin sheet: one z layer
  expectExact(cloud(500, 3), 0.013f);         // many empty cells, blocks of 8
  expectExact(std::vector<Vec3f>(50, Vec3f(0.3f)), 0.1f);  // all coincident
  expectExact({}, 0.1f);
}

TEST(CellGrid, EveryFlyWithinTheCellSizeIsFound) {
  auto pts = cloud(4000, 4);
  const float cell = 0.06f;
  CellGrid g;
  g.build(pts, cell, 1);
  for (size_t q = 0; q < pts.size(); q += 13) {
    size_t found = 0, within = 0;
    g.forEachNear(pts[q], [&](uint32_t, const Vec3f& p) { found += (p - pts[q]).length() < cell; });
    for (const auto& p : pts) within += (p - pts[q]).length() < cell;
    EXPECT_EQ(found, within);
  }
}

TEST(CellGrid, LayoutIndependentOfThreads) {
  auto pts = cloud(20000, 5);
  CellGrid a, b;
  a.build(pts, 0.02f, 1);
  b.build(pts, 0.02f, 2);
  EXPECT_EQ(a.sortedIndex(), b.sortedIndex());
  EXPECT_EQ(a.blockStart(), b.blockStart());
}
