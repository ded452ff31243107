// Separable tricubic reconstructions of a volume's voxels, with value,
// gradient and Hessian in window units: the uniform cubic B-spline (its
// taps, for the blurred copies surface/curvature.h reconstructs) and the
// interpolating Catmull–Rom tricubic of the volume itself (CubicField),
// which scans sample with interpolation = "cubic" and contours are traced on.
#pragma once
#include <array>
#include <cstddef>

#include "core/geometry.h"

namespace vf {

class Volume;

// Value, gradient and Hessian of a reconstructed field, in window units.
struct FieldDerivatives {
  double value = 0.0;
  Vec3d gradient{0.0};
  Mat3d hessian = Mat3d::zero();
};

// The weights (value, first and second derivative) of the four taps at
// floor(x) - 1 .. floor(x) + 2 along one axis of n samples, and the taps'
// indices clamped to the grid (the edge value outside it).
struct CubicTaps {
  double w[4], d[4], dd[4];
  long i[4];
};
CubicTaps bsplineTaps(double x, size_t n);
CubicTaps catmullRomTaps(double x, size_t n);
// Value, gradient and Hessian of the separable cubic with these taps over
// x-fastest `data` of `dims`, in window units (s: index units per window
// unit along each axis).
FieldDerivatives cubicTapSum(const float* data, const std::array<size_t, 3>& dims, const CubicTaps& tx,
                             const CubicTaps& ty, const CubicTaps& tz, const Vec3d& s);

// The interpolating Catmull–Rom tricubic of the volume itself, unblurred:
// it passes through every voxel's value, so thin sheets and rods keep the
// peak values the B-spline (an approximating, smoothing spline) lowers
// below their iso-value; C1, with a Hessian that jumps across cell faces.
// Taps outside the grid take the edge value. The volume must outlive it.
class CubicField {
 public:
  explicit CubicField(const Volume& volume);
  FieldDerivatives derivatives(const Vec3d& window) const;
  // The value and gradient alone, the same numbers derivatives() gives (the
  // same taps summed in the same order) without the Hessian's cost: what
  // location and reprojection sample (a scan's interpolation = "cubic",
  // Volume::surfaceSample). kernels/volume_sampling.cl has its float twin.
  double valueGradient(const Vec3d& window, Vec3d& gradient) const;
  // The value alone at a continuous index position (no window scaling).
  double valueAtIndex(double x, double y, double z) const;

 private:
  const float* data_;
  std::array<size_t, 3> dims_{};
  Vec3d indexPerWindow_{1.0};
};

}  // namespace vf
