#include "particles/cell_grid.h"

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
  for (int a = 0; a < 3; ++a) {
    const double d = std::floor(double(hi[a] - lo[a]) / cell) + 1;
    // A runaway fly must not make the row table explode: cap each axis.
    dims_[a] = int32_t(std::clamp(d, 1.0, 4096.0));
  }
  const size_t rows = size_t(dims_[1]) * size_t(dims_[2]);
  rowOfFly_.resize(n);
  cellXOfFly_.resize(n);
  parallelFor(n, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const auto c = cellOf(positions[i]);
      rowOfFly_[i] = uint32_t(size_t(c[1]) + size_t(dims_[1]) * size_t(c[2]));
      cellXOfFly_[i] = c[0];
    }
  });
  // Counting sort by row (stable: fly order within a row)...
  rowStart_.assign(rows + 1, 0);
  for (size_t i = 0; i < n; ++i) ++rowStart_[rowOfFly_[i] + 1];
  for (size_t r = 0; r < rows; ++r) rowStart_[r + 1] += rowStart_[r];
  sortedIndex_.resize(n);
  {
    std::vector<uint32_t> fill(rowStart_.begin(), rowStart_.end() - 1);
    for (size_t i = 0; i < n; ++i) sortedIndex_[fill[rowOfFly_[i]]++] = uint32_t(i);
  }
  // ...then each row by x cell, keeping fly order among equals. Rows on a
  // surface are short, and an insertion sort needs no scratch allocation.
  parallelFor(rows, threads, [&](size_t b, size_t e) {
    for (size_t r = b; r < e; ++r) {
      uint32_t* row = sortedIndex_.data() + rowStart_[r];
      const size_t len = rowStart_[r + 1] - rowStart_[r];
      for (size_t x = 1; x < len; ++x) {
        const uint32_t fly = row[x];
        const int32_t key = cellXOfFly_[fly];
        size_t y = x;
        for (; y > 0 && cellXOfFly_[row[y - 1]] > key; --y) row[y] = row[y - 1];
        row[y] = fly;
      }
    }
  });
  // Block offsets: per row, the first fly at or past each block's x cell.
  blocksPerRow_ = (dims_[0] + kBlock - 1) / kBlock;
  blockStart_.resize(rows * size_t(blocksPerRow_) + 1);
  parallelFor(rows, threads, [&](size_t b, size_t e) {
    for (size_t r = b; r < e; ++r) {
      uint32_t s = rowStart_[r];
      for (int32_t blk = 0; blk < blocksPerRow_; ++blk) {
        while (s < rowStart_[r + 1] && cellXOfFly_[sortedIndex_[s]] < blk * kBlock) ++s;
        blockStart_[r * size_t(blocksPerRow_) + size_t(blk)] = s;
      }
    }
  });
  blockStart_.back() = uint32_t(n);
  sortedPos_.resize(n);
  parallelFor(n, threads, [&](size_t b, size_t e) {
    for (size_t s = b; s < e; ++s) {
      const uint32_t i = sortedIndex_[s];
      sortedPos_[s] = {positions[i][0], positions[i][1], positions[i][2], float(cellXOfFly_[i])};
    }
  });
}

}  // namespace vf
