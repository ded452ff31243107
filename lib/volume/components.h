// Connected components of a thresholded volume: the voxels whose raw value
// lies in [lo, hi] are grouped by 6-connectivity (faces) or 26-connectivity
// (faces, edges and corners), ranked by size, and written as a label map
// (docs/labels.md, `volumeflies labels`).
#pragma once
#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/limits.h"
#include "volume/voxel_data.h"

namespace vf {

struct ComponentOptions {
  double lo = 0.0;                                     // raw value, inclusive
  double hi = std::numeric_limits<double>::infinity();  // inclusive; +inf: no upper bound
  int connectivity = 6;                                // 6 or 26
  size_t maxComponents = 0;                            // keep the N largest; 0: all
  uint64_t minVoxels = 1;                              // drop components smaller than this
  ResourceLimits limits;                               // what labelling may allocate
};

struct Component {
  uint64_t voxels = 0;
  size_t firstVoxel = 0;           // lowest voxel index (x fastest), the tie-breaker
  std::array<size_t, 3> lo{0, 0, 0}, hi{0, 0, 0};  // index bounding box, inclusive
};

struct ComponentResult {
  // uint16 label map on the input's grid (dims, spacing, origin, direction,
  // space): 0 background, 1..N the kept components, 1 the largest.
  VoxelData labels;
  std::vector<Component> components;  // components[i] is label i + 1
  size_t found = 0;                   // components before min_voxels and max_components
  uint64_t inRange = 0;               // voxels in [lo, hi]
};

// The connected components of `data`'s voxels in [opt.lo, opt.hi], sorted by
// voxel count descending (ties: the lowest voxel index first, so the result
// never depends on anything but the input), those under opt.minVoxels
// dropped and the first opt.maxComponents kept. Iterative two-pass
// union-find; memory is checked against opt.limits before allocating.
// BadInput when lo > hi, the connectivity is not 6 or 26, or more than
// 65,535 components would be kept (uint16).
ComponentResult labelComponents(const VoxelData& data, const ComponentOptions& opt);

// The most labels a uint16 label map holds besides the background.
constexpr size_t kMaxComponents = 65535;

}  // namespace vf
