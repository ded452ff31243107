// The volume as the flies and the meshed truth see it: the trilinear
// interpolant of the voxels, with the gradient interpolated trilinearly from
// the voxels' central differences (continuous, unlike the trilinear
// interpolant's own gradient, which jumps across every cell face) and its
// derivative as the Hessian. Its iso-surface is the one the flies sit on;
// the occluding contour traced on it lies where the ray-cast mesh of the
// same surface has its outline, to a small fraction of a voxel, also
// between the thick slices of an anisotropic scan, where a cubic bends
// differently from the linear interpolation between slices.
#pragma once
#include <array>

#include "core/geometry.h"
#include "surface/curvature.h"

namespace vf {

class Volume;

class GradientField {
 public:
  explicit GradientField(const Volume& volume);  // the volume must outlive it
  FieldDerivatives derivatives(const Vec3d& window) const;

 private:
  const float* data_;
  std::array<size_t, 3> dims_{};
  Vec3d indexPerWindow_{1.0};
};

}  // namespace vf
