#include "neighbours/cell_grid.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/parallel.h"

namespace vf {

std::array<int32_t, 3> CellGrid::cellOf(const Vec3f& p) const {
  std::array<int32_t, 3> c;
  for (int a = 0; a < 3; ++a)
    c[a] = std::clamp(int32_t(std::floor((p[a] - origin_[a]) / cell_)), 0, dims_[a] - 1);
  return c;
}

void CellGrid::build(const std::vector<Vec3f>& positions, float cell, int threads) {
  if (!(cell > 0.0f)) internalError("CellGrid: cell size must be positive");
  cell_ = cell;
  const size_t n = positions.size();
  Vec3f lo(0.0f), hi(0.0f);
  if (n) {
    lo = hi = positions[0];
    for (const auto& p : positions)
      for (int a = 0; a < 3; ++a) { lo[a] = std::min(lo[a], p[a]); hi[a] = std::max(hi[a], p[a]); }
  }
  origin_ = lo;
  size_t cells = 1;
  for (int a = 0; a < 3; ++a) {
    double d = std::floor(double(hi[a] - lo[a]) / cell) + 1;
    // A runaway fly must not make the grid explode: cap each axis.
    dims_[a] = int32_t(std::clamp(d, 1.0, 2048.0));
    cells *= size_t(dims_[a]);
  }
  cellOfFly_.resize(n);
  parallelFor(n, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      auto c = cellOf(positions[i]);
      cellOfFly_[i] = uint32_t(size_t(c[0]) + size_t(dims_[0]) * (size_t(c[1]) + size_t(dims_[1]) * size_t(c[2])));
    }
  });
  cellStart_.assign(cells + 1, 0);
  for (size_t i = 0; i < n; ++i) ++cellStart_[cellOfFly_[i] + 1];
  for (size_t c = 0; c < cells; ++c) cellStart_[c + 1] += cellStart_[c];
  sortedIndex_.resize(n);
  sortedPos_.resize(n);
  std::vector<uint32_t> fill(cellStart_.begin(), cellStart_.end() - 1);
  for (size_t i = 0; i < n; ++i) {
    const uint32_t s = fill[cellOfFly_[i]]++;
    sortedIndex_[s] = uint32_t(i);
    sortedPos_[s] = {positions[i][0], positions[i][1], positions[i][2], 0.0f};
  }
}

}  // namespace vf
