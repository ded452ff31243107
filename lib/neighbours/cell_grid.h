// The one neighbour structure (thesis 4.2.1): flies binned into cubic cells
// of side `cell` (σ), so every fly within σ of a point lies in the 3×3×3
// cells around it. Flattened by rows: flies are sorted by (z, y) cell row
// and, within a row, by x cell then fly index; rowStart gives each row's
// range. A query visits the 9 rows around a cell and, in each, the run of x
// cells [cx−1, cx+1] (a short binary search, rows hold few flies on a
// surface). Storing rows rather than every cell keeps the structure small
// (one offset per row instead of one per cell: 200 KB rather than 50 MB at
// σ = 0.004 on a unit window), which matters because it is rebuilt and sent
// to the OpenCL device every step. Exactly this layout is what the kernels
// read. The order is a pure function of the positions, so results never
// depend on threads.
//
// Cost: O(flies + rows) to build; memory 4 bytes per row plus 20 per fly.
#pragma once
#include <algorithm>
#include <array>
#include <cstdint>
#include <vector>

#include <openvdb/math/Vec3.h>

namespace vf {

using Vec3f = openvdb::math::Vec3s;

class CellGrid {
 public:
  // Bins `positions` into cells of side `cell` (> 0) over their bounding box.
  void build(const std::vector<Vec3f>& positions, float cell, int threads);

  float cell() const { return cell_; }
  const std::array<int32_t, 3>& dims() const { return dims_; }
  const Vec3f& origin() const { return origin_; }
  // Offsets into the sorted arrays per (z, y) row, size dims[1]*dims[2] + 1.
  const std::vector<uint32_t>& rowStart() const { return rowStart_; }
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
        uint32_t b = rowStart_[row], e = rowStart_[row + 1];
        while (b < e) {  // first fly with x cell >= cx - 1
          const uint32_t m = (b + e) / 2;
          if (sortedPos_[m][3] < xlo) b = m + 1; else e = m;
        }
        for (uint32_t s = b, end = rowStart_[row + 1]; s < end && sortedPos_[s][3] <= xhi; ++s) {
          const auto& q = sortedPos_[s];
          fn(sortedIndex_[s], Vec3f(q[0], q[1], q[2]));
        }
      }
  }

 private:
  float cell_ = 1.0f;
  Vec3f origin_{0.0f};
  std::array<int32_t, 3> dims_{1, 1, 1};
  std::vector<uint32_t> rowStart_, sortedIndex_, rowOfFly_;
  std::vector<int32_t> cellXOfFly_;
  std::vector<std::array<float, 4>> sortedPos_;
};

}  // namespace vf
