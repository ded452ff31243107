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
#include <cstdint>
#include <memory>
#include <mutex>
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
  size_t index(size_t i, size_t j, size_t k) const { return i + blocks_[0] * (j + blocks_[1] * k); }

  // Where a walk whose ray lies below every iso-value (the usual state of a
  // line of sight: it starts just outside its fly's surface) need not look,
  // for the smallest iso-value `level`. Both are exact: a block at clearance
  // d has no corner value at or above the level in any block within d − 1
  // of it (chessboard distance, in blocks), so a ray leaves that cube of
  // blocks in one step; a cell whose bit is clear has all eight corners
  // below the level, so its corners need not be read.
  struct Below {
    double level = 0.0;
    std::vector<uint8_t> clearance;  // per block (index()), 0 where the block reaches the level, capped at 255
    std::vector<uint64_t> cells;     // per block, kCellWords words: bit x + kBlock (y + kBlock z), the cell's corner max >= level
  };
  static constexpr size_t kCellWords = kBlock * kBlock * kBlock / 64;
  // Made on first use per level and kept (the last few levels) with the
  // ranges. `volume` must be the one the ranges were made from.
  std::shared_ptr<const Below> below(const Volume& volume, double level, int threads = 0) const;

  // The cells a surface of the iso-values can cross: those whose corner
  // range reaches one of them (to a hair, so rounding in the walk cannot
  // meet a surface outside them). A line of sight that starts off a
  // surface meets a surface first in one of these cells, so its walk can
  // end where it has passed the last of them it could meet (ShellDepth).
  struct Shell {
    std::vector<double> iso;
    std::vector<uint32_t> cells;  // each cell's lowest voxel, x + nx (y + ny z)
    // False, with no cells listed, when the voxels are too many to name in
    // 32 bits or the shell holds more than a tenth of the cells (noise at
    // the iso-value): then no walk is shortened.
    bool complete = true;
  };
  // Kept like below(), per set of iso-values.
  std::shared_ptr<const Shell> shell(const Volume& volume, const std::vector<double>& iso, int threads = 0) const;

 private:
  std::shared_ptr<const Below> makeBelow(const Volume& volume, double level, int threads) const;
  std::shared_ptr<const Shell> makeShell(const Volume& volume, const std::vector<double>& iso, int threads) const;

  std::array<size_t, 3> blocks_{};
  std::vector<float> lo_, hi_;
  std::array<size_t, 3> dims_{};
  mutable std::mutex belowMutex_;  // guards belows_ and shells_
  mutable std::vector<std::shared_ptr<const Below>> belows_;
  mutable std::vector<std::shared_ptr<const Shell>> shells_;
};

// The chessboard distance transform of `obstacle` over an n[0] × n[1] × n[2]
// grid (x fastest): per entry, the distance to the nearest obstacle (0 on
// one), capped at 255; 255 everywhere when there is none. Two chamfer passes
// with unit weights over the 26 neighbours, which is exact for this metric.
std::vector<uint8_t> chessboardDistance(const std::vector<uint8_t>& obstacle, const std::array<size_t, 3>& n);

// The session's CellRanges of `volume`, made on first use and kept until the
// volume is destroyed (keyed like the blur cache: by the volume's grid
// handle, held weakly) or the session is released.
std::shared_ptr<const CellRanges> cellRanges(Session& session, const Volume& volume, int threads = 0);

}  // namespace vf
