// Where a line of sight towards the eye can stop looking: per tile of the
// page, the depth nearest the eye of any block of cells (CellRanges) that
// holds a value at or above the lowest iso-value of a walk. In front of it,
// a ray that projects into the tile passes only cells whose every value lies
// below every iso-value. The near-field walk (trilinear_ray.h) of a fly
// whose own side is below every iso-value (the usual case: one surface,
// flies just outside it) then ends there instead of where the ray leaves the
// data, with the same answer: past that depth its cells can neither
// re-enter the fly's own material nor cross another surface. For a view of
// a surface seen from outside this is most of the walk's length (the air
// between the surface and the data box).
//
// Cost: one projection of 8 corners per block holding a value that high
// (a few thousand on a 256³ scan) and a write per tile its box covers.
#pragma once
#include <vector>

#include "core/geometry.h"
#include "view/camera.h"
#include "view/cell_ranges.h"
#include "volume/volume.h"

namespace vf {

class ClearDepth {
 public:
  // Tiles across the page's longer side.
  static constexpr int kTiles = 256;

  // For the walk through `volume`'s iso-values `iso` with its `ranges`.
  // Without blocks at or above the lowest iso-value, or with a corner of a
  // block behind a perspective eye, every bound is infinite (no shortening).
  ClearDepth(const Volume& volume, const CellRanges& ranges, const std::vector<double>& iso, const Camera& cam);

  // The walk length (window units) from s towards the eye beyond which no
  // block at or above the lowest iso-value lies, with a voxel's margin;
  // +inf when unknown (off the page, or no map).
  double reach(const Vec3d& s) const;
  // The lowest iso-value: the bound holds for a ray whose start lies below
  // every iso-value other than its own one, and its own one no lower than this.
  double lowestIso() const { return lowest_; }

 private:
  const Camera* cam_;
  int nx_ = 0, ny_ = 0;
  double tile_ = 1.0;  // page points per tile
  double margin_ = 0.0;
  double lowest_ = 0.0;
  bool valid_ = false;
  std::vector<float> nearest_;  // per tile, the nearest depth; +inf where no block projects
};

}  // namespace vf
