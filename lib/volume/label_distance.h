// The signed distance (mm) to a set of labels of a label map, on the label
// map's own grid: negative inside (to the nearest voxel outside), positive
// outside (to the nearest voxel inside), so its trilinear zero lies halfway
// between the voxels, where the indicator's 0.5 does. Regions with a margin
// keep the points where it is at most the margin. Computed only over the
// labels' bounding box grown by what a margin can reach, by the exact
// separable squared-distance transform (Felzenszwalb & Huttenlocher) with
// the grid's own spacing per axis.
#pragma once
#include <array>
#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "core/limits.h"
#include "volume/voxel_data.h"

namespace vf {

class LabelDistance {
 public:
  // `reachMm`: how far from the labels the distance must be right (the
  // largest |margin| asked for); farther points report +reachMm + a voxel.
  LabelDistance(const VoxelData& labels, const std::vector<int64_t>& values, double reachMm,
                const ResourceLimits& limits, const std::string& what);
  // At a patient point (LPS mm), trilinear.
  double at(const Vec3d& lps) const;
  bool empty() const { return values_.empty(); }
  // The box the distance was computed over (voxels of the label grid), its
  // values x fastest, and what points beyond it report.
  const std::array<size_t, 3>& boxLow() const { return lo_; }
  const std::array<size_t, 3>& boxDims() const { return dims_; }
  const std::vector<float>& boxValues() const { return values_; }
  double farValue() const { return far_; }
  // The patient corners of a box of the label grid holding every point
  // where at() <= level (level below farValue()); none when there is none.
  // A region's bounds (particles/domain.h): location walks only that box.
  std::vector<Vec3d> cornersAtMost(double level) const;
  // With `above`, true only when at() > level everywhere within radiusMm
  // of lps; else only when at() <= level everywhere there. False when that
  // cannot be shown cheaply (the ball meets the computed box's edge).
  bool ballBeyond(const Vec3d& lps, double radiusMm, double level, bool above) const;

 private:
  std::array<size_t, 3> lo_{}, dims_{};  // the computed box within the label grid
  Vec3d spacing_, origin_;
  openvdb::math::Mat3d toVoxel_, toPatient_;  // patient offset <-> index of the box
  Vec3d patientOrigin_;
  double far_ = 0.0;
  double lipschitz_ = 0.0;  // the most at() changes per mm (ballBeyond)
  std::vector<float> values_;
};

}  // namespace vf
