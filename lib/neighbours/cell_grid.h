// The one neighbour structure (thesis 4.2.1): flies binned into cubic cells
// of side `cell` (σ), so every fly within σ of a point lies in the 3×3×3
// cells around it. Built by a counting sort over a dense cell grid spanning
// the flies' bounding box, then flattened — cell start offsets plus the flies'
// positions in cell order — which is also exactly what the OpenCL kernels
// read. Rebuilt each step (build/commit, then read-only queries). The sort is
// stable, so the order within a cell is fly order and results never depend on
// threads.
//
// Cost: O(flies + cells) time; memory 4 bytes per cell plus 20 per fly.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include <openvdb/math/Vec3.h>

namespace vf {

using Vec3f = openvdb::math::Vec3s;

class CellGrid {
 public:
  // Bins `positions` into cells of side `cell` (> 0).
  void build(const std::vector<Vec3f>& positions, float cell, int threads);

  float cell() const { return cell_; }
  const std::array<int32_t, 3>& dims() const { return dims_; }
  const Vec3f& origin() const { return origin_; }
  // Offsets into sortedIndex per cell (size cells + 1), x fastest.
  const std::vector<uint32_t>& cellStart() const { return cellStart_; }
  const std::vector<uint32_t>& sortedIndex() const { return sortedIndex_; }
  // Positions in cell order, padded to 4 floats for the kernels.
  const std::vector<std::array<float, 4>>& sortedPosition() const { return sortedPos_; }

  std::array<int32_t, 3> cellOf(const Vec3f& p) const;
  // Calls fn(flyIndex, position) for each fly in the 27 cells around p.
  template <typename Fn>
  void forEachNear(const Vec3f& p, Fn&& fn) const {
    auto c = cellOf(p);
    for (int z = std::max(c[2] - 1, 0); z <= std::min(c[2] + 1, dims_[2] - 1); ++z)
      for (int y = std::max(c[1] - 1, 0); y <= std::min(c[1] + 1, dims_[1] - 1); ++y) {
        const size_t row = size_t(dims_[0]) * (size_t(y) + size_t(dims_[1]) * size_t(z));
        const size_t x0 = row + size_t(std::max(c[0] - 1, 0)), x1 = row + size_t(std::min(c[0] + 1, dims_[0] - 1));
        for (uint32_t s = cellStart_[x0]; s < cellStart_[x1 + 1]; ++s) {
          const auto& q = sortedPos_[s];
          fn(sortedIndex_[s], Vec3f(q[0], q[1], q[2]));
        }
      }
  }

 private:
  float cell_ = 1.0f;
  Vec3f origin_{0.0f};
  std::array<int32_t, 3> dims_{1, 1, 1};
  std::vector<uint32_t> cellStart_, sortedIndex_, cellOfFly_;
  std::vector<std::array<float, 4>> sortedPos_;
};

}  // namespace vf
