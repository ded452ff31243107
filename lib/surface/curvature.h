// Principal curvature of iso-surfaces (thesis 5.3.1, after Kindlmann et al.
// 2003), the shape index (eq 5.10) and the field reliability (eq 5.11);
// CurvatureData is the result at one point (A.1.5).
//
// Reconstruction. The volume is blurred with a Gaussian of σ voxels
// (BlurredVolume, cached per volume and σ) and the blurred samples are
// reconstructed with the uniform cubic B-spline and its first and second
// derivatives — Teem's cubic:1,0 / cubicd:1,0 / cubicdd:1,0. The B-spline is
// C2, so the Hessian is continuous, and it reproduces linear fields exactly;
// it approximates rather than interpolates, adding a smoothing of its own
// (variance 1/3 voxel², like a Gaussian of 0.58 voxels). 4x4x4 taps per
// point give the value, gradient and Hessian together.
//
// Curvature. With g the gradient and H the Hessian of the blurred field,
// n = -g/|g| (pointing towards lower values: outwards from a bright object)
// and P = I - n nᵀ, the geometry tensor is G = -P H P / |g|. Its eigenvalues
// in the tangent plane are the principal curvatures κ1 ≥ κ2 and its
// eigenvectors there the principal directions. Sign: a bright object's
// convex surface has positive curvature — a sphere bright inside gives
// κ1 = κ2 = +1/R, a dark hole in bright material -1/R. Units: 1/window
// (the window's longest side is 1), so a sphere of radius 0.35 window has
// κ = 2.857. G is solved as the 2x2 symmetric tangent block in an
// orthonormal tangent basis (one exact Jacobi rotation), which never
// confuses the normal's zero eigenvalue with a curvature.
//
// Shape index (eq 5.10, the thesis's formula as written):
// s = (2/π) arctan((κ2 + κ1) / (κ2 - κ1)), κ1 ≥ κ2. With the sign above a
// convex cap (sphere) has s = -1, a convex ridge (cylinder) -1/2, a saddle
// with κ2 = -κ1 0, a concave rut +1/2 and a cup +1; κ1 = κ2 = 0 gives 0.
// Reliability (eq 5.11): ρ = 0 when |κ1| < ε and |κ2| < ε, else
// 1 - |2(|s| - 1/2)|: 1 on cylinders, 0 on spheres and symmetric saddles.
#pragma once
#include <array>
#include <memory>

#include "core/geometry.h"
#include "volume/blurred_volume.h"
#include "volume/cubic_field.h"
#include "volume/volume.h"

namespace vf {

struct CurvatureData {
  Vec3d k1{0.0}, k2{0.0};          // unit principal directions (tangent), for kappa1 and kappa2
  double kappa1 = 0.0, kappa2 = 0.0;  // κ1 ≥ κ2, 1/window units, positive where convex
  double shapeIndex = 0.0;         // eq 5.10, -1..1
  double rho = 0.0;                // eq 5.11, 0..1
  // False where the gradient vanishes (no surface direction): curvatures,
  // s and ρ are then 0 and the directions any tangent pair (or zero when no
  // normal was given).
  bool valid = false;
};

double shapeIndex(double kappa1, double kappa2);                    // eq 5.10
double fieldReliability(double kappa1, double kappa2, double epsilon);  // eq 5.11

// Kindlmann's geometry tensor G = -P H P / |g| (zero when g = 0).
Mat3d geometryTensor(const Vec3d& gradient, const Mat3d& hessian);
// Curvature from the derivatives at a point. With `tangentTo` (a unit
// normal, e.g. the fly's) the directions are projected into the plane
// perpendicular to it, so they are tangent to that surface; the curvatures
// are always the field's own. (k1, k2, normal) is right-handed.
CurvatureData curvatureFromDerivatives(const Vec3d& gradient, const Mat3d& hessian, double epsilon,
                                       const Vec3d* tangentTo = nullptr);

// The cubic B-spline reconstruction of a blurred volume. Cheap to copy; safe
// to use from many threads.
class CurvatureField {
 public:
  // Blurs through the cache (threads for the blur: 0 = all cores).
  // The blurred copy comes from the session's cache (volume/blurred_volume.h).
  CurvatureField(Session& session, const Volume& volume, double sigmaVoxels, int threads = 0);
  CurvatureField(const Volume& volume, std::shared_ptr<const BlurredVolume> blurred);

  // Derivatives at a window position. Taps outside the grid take the edge
  // value (Volume's border rule), so any position is safe.
  FieldDerivatives derivatives(const Vec3d& window) const;
  CurvatureData at(const Vec3d& window, double epsilon) const;
  // Directions made tangent to `normal` (unit).
  CurvatureData at(const Vec3d& window, const Vec3d& normal, double epsilon) const;

  const BlurredVolume& blurred() const { return *blurred_; }
  const std::shared_ptr<const BlurredVolume>& blurredHandle() const { return blurred_; }
  // True when constructing this field computed the blur, false when it came
  // from the cache (or was passed in).
  bool blurComputed() const { return computed_; }

 private:
  std::shared_ptr<const BlurredVolume> blurred_;
  Vec3d indexPerWindow_{1.0};
  bool computed_ = false;
};

}  // namespace vf
