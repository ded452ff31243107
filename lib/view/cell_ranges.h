// The range of a volume's trilinear field over blocks of cells: a one-level
// min/max pyramid. The near-field walk (trilinear_ray.h) runs every
// candidate-visible fly's line of sight to where it leaves the data; a block
// that no iso-surface of the walk can cross (its corner values all on one
// side of every iso-value) is stepped over whole, so the walk costs what the
// cells near surfaces cost, not the ray's length. The corner values bound the
// interpolant inside a cell, so skipping on them is exact, not a sampling.
#pragma once
#include <array>
#include <cstddef>
#include <memory>
#include <vector>

#include "core/session.h"
#include "volume/volume.h"

namespace vf {

class CellRanges {
 public:
  // Cells per block along each axis: at 8 a 256³ scan's ray crosses about 50
  // blocks instead of 400 cells, and the ranges take 1/64 of the dense
  // array's bytes.
  static constexpr size_t kBlock = 8;

  // Threads 0 = all cores; the result does not depend on them.
  CellRanges(const Volume& volume, int threads = 0);

  const std::array<size_t, 3>& blocks() const { return blocks_; }
  // Corner-value range of block (i, j, k): over the voxels
  // [i·kBlock, min((i+1)·kBlock, n-1)] of each axis.
  float lo(size_t i, size_t j, size_t k) const { return lo_[index(i, j, k)]; }
  float hi(size_t i, size_t j, size_t k) const { return hi_[index(i, j, k)]; }

 private:
  size_t index(size_t i, size_t j, size_t k) const { return i + blocks_[0] * (j + blocks_[1] * k); }
  std::array<size_t, 3> blocks_{};
  std::vector<float> lo_, hi_;
};

// The session's CellRanges of `volume`, made on first use and kept until the
// volume is destroyed (keyed like the blur cache: by the volume's grid
// handle, held weakly) or the session is released.
std::shared_ptr<const CellRanges> cellRanges(Session& session, const Volume& volume, int threads = 0);

}  // namespace vf
