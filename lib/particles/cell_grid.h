// The one neighbour structure (thesis 4.2.1): flies binned into cubic cells
// of side `cell` (σ), so every fly within σ of a point lies in the 3×3×3
// cells around it. Flattened by rows: flies are sorted by (z, y) cell row
// and, within a row, by x cell then fly index. blockStart holds, per row,
// the first fly of every block of kBlock x cells; the next row's first block
// ends the row. A query visits the 9 rows around a cell and scans each from
// the block holding cx−1 to the first fly past cx+1. One offset per block
// rather than per cell keeps the structure kBlock times smaller (6 MB instead
// of 50 MB at σ = 0.004 on a unit window), which matters because it is
// rebuilt and sent to the OpenCL device every step, while the scan skips at
// most kBlock−1 cells. Exactly this layout is what the kernels read. The
// order is a pure function of the positions, so results never depend on
// threads.
//
// Cost: O(flies + cells / kBlock) to build and in memory (4 bytes per block,
// 20 per fly).
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include "core/geometry.h"

namespace vf {

class CellGrid {
 public:
  // Bins `positions` into cells of side `cell` (> 0) over their bounding box.
  void build(const std::vector<Vec3f>& positions, float cell, int threads);

  static constexpr int kBlock = 8;

  float cell() const { return cell_; }
  const std::array<int32_t, 3>& dims() const { return dims_; }
  const Vec3f& origin() const { return origin_; }
  // Blocks per row, and offsets into the sorted arrays per (row, block),
  // size rows * blocksPerRow + 1.
  int32_t blocksPerRow() const { return blocksPerRow_; }
  const std::vector<uint32_t>& blockStart() const { return blockStart_; }
  const std::vector<uint32_t>& sortedIndex() const { return sortedIndex_; }
  // Positions in sorted order; the fourth float is the fly's x cell.
  const std::vector<std::array<float, 4>>& sortedPosition() const { return sortedPos_; }

  std::array<int32_t, 3> cellOf(const Vec3f& p) const;

  // Calls fn(flyIndex, position) for each fly in the 27 cells around p.
  template <typename Fn>
  void forEachNear(const Vec3f& p, Fn&& fn) const {
    const auto c = cellOf(p);
    const float xlo = float(c[0] - 1), xhi = float(c[0] + 1);
    for (int z = std::max(c[2] - 1, 0); z <= std::min(c[2] + 1, dims_[2] - 1); ++z)
      for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, dims_[1] - 1); ++y) {
        const size_t row = size_t(y) + size_t(dims_[1]) * size_t(z);
        const size_t first = row * size_t(blocksPerRow_);
        const uint32_t end = blockStart_[first + size_t(blocksPerRow_)];
        for (uint32_t s = blockStart_[first + size_t(std::max(c[0] - 1, 0) / kBlock)];
             s < end && sortedPos_[s][3] <= xhi; ++s) {
          const auto& q = sortedPos_[s];
          if (q[3] >= xlo) fn(sortedIndex_[s], Vec3f(q[0], q[1], q[2]));
        }
      }
  }

 private:
  float cell_ = 1.0f;
  Vec3f origin_{0.0f};
  std::array<int32_t, 3> dims_{1, 1, 1};
  int32_t blocksPerRow_ = 1;
  std::vector<uint32_t> blockStart_, rowStart_, sortedIndex_, rowOfFly_;
  std::vector<int32_t> cellXOfFly_;
  std::vector<std::array<float, 4>> sortedPos_;
};

}  // namespace vf
