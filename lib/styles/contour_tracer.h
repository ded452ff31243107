// Curves on an iso-surface traced on the volume's own field, not between
// flies (Burns et al. 2005): the points where f = iso and a second,
// view-dependent condition c = 0 hold together. For occluding contours c is
// ∇f·e (orthographic) or ∇f·(eye − p) (perspective); for suggestive
// contours it is the radial curvature κr. A seed is projected onto both
// conditions by minimum-norm Newton steps; the curve is then followed by a
// predictor along t = ∇f × ∇c and the same Newton corrector, until it leaves
// the data or the swarm's domain, closes, meets a curve traced before, or
// the conditions stop defining a curve (∇f ∥ ∇c, a vanishing gradient).
//
// The field is a cubic of the volume (surface/curvature.h): by default the
// interpolating Catmull–Rom tricubic of the volume itself, whose iso-surface
// keeps thin sheets and rods (the B-spline's smoothing lowers them below the
// iso-value) and lies within a fraction of a voxel of the trilinear one the
// flies sit on; or the B-spline of the volume blurred at a chosen scale, C²
// and calmer on noisy scans.
//
// Seeds are taken in the caller's order and curves traced one after the
// other, so the result does not depend on the thread count; projecting the
// seeds, the expensive part, runs in parallel.
#pragma once
#include <cstdint>
#include <functional>
#include <vector>

#include "core/geometry.h"
#include "surface/curvature.h"
#include "view/camera.h"

namespace vf {

class FlyDomain;
class Volume;

// The field traced on: value, gradient and Hessian at a window point
// (CubicField, or CurvatureField for a blurred one).
using ContourField = std::function<FieldDerivatives(const Vec3d&)>;

// The second condition: its value and gradient at p from the field's
// derivatives there (value, gradient, Hessian at p).
struct ContourCondition {
  std::function<double(const Vec3d& p, const FieldDerivatives& d)> value;
  std::function<Vec3d(const Vec3d& p, const FieldDerivatives& d)> gradient;
};

// n·e = 0: the occluding contour for this camera.
ContourCondition silhouetteCondition(const Camera& cam);

// The predictor step halves where the curve turns by more than 30 degrees
// in a step, down to this fraction of the set step.
constexpr double kMaxHalvings = 8.0;

struct ContourTraceSettings {
  double iso = 0.0;        // normalised, as Swarm::isoNormalised
  double step = 0.01;      // predictor step, window units
  double seedReach = 0.0;  // a seed may move this far onto the curve (window units); 0 = 4 steps
  size_t maxPoints = 1u << 20;  // over all curves: a bound on the work, never reached on real scans
  // Newton stops when its step is below this many voxels; project() takes
  // at most `iterations` steps (the corrector 8).
  double tolerance = 1e-3;
  int iterations = 12;
  // A cheap test of whether the view may see a point (the ID buffer's
  // depths): a trace stops after `hiddenRun` points in a row it fails, so
  // the long stretches of contour behind other surfaces are not traced for
  // nothing. Null: traced through.
  std::function<bool(const Vec3d&)> maySee;
  int hiddenRun = 8;
  const FlyDomain* domain = nullptr;
};

struct ContourCurve {
  std::vector<Vec3d> points;  // window coordinates, in order along the curve
  bool closed = false;        // the last point joins the first
};

class ContourTracer {
 public:
  ContourTracer(const Volume& volume, ContourField field, ContourCondition condition,
                const ContourTraceSettings& s);

  // p moved onto both conditions; false when Newton does not converge within
  // the seed reach or leaves the data.
  bool project(const Vec3d& p, Vec3d& out) const;
  // The curves through the seeds (window points, taken in order, group
  // after group); a seed within two steps of a curve already traced adds
  // nothing. A group's seeds that lie within the seed reach of a curve the
  // groups before traced are dropped before projection, which runs on
  // `threads`, group by group.
  std::vector<ContourCurve> trace(const std::vector<std::vector<Vec3d>>& groups, int threads) const;

  double step() const { return s_.step; }

 private:
  struct Grid;
  // Newton steps onto both conditions from p, moving at most `reach`.
  // With `tangent`, also the unit t = ∇f × ∇c where it converged.
  bool correct(const Vec3d& p, double reach, int iterations, Vec3d& out, Vec3d* tangent = nullptr) const;
  bool tangent(const Vec3d& p, Vec3d& t) const;
  bool inside(const Vec3d& p) const;
  // Follows the curve from `start` along ±t0; appends to `out`. Returns
  // true when it closed on `start`.
  bool follow(const Vec3d& start, Vec3d t0, uint32_t curve, Grid& grid, std::vector<Vec3d>& out) const;

  const Volume& volume_;
  ContourField field_;
  ContourCondition c_;
  ContourTraceSettings s_;
  double voxel_;
};

}  // namespace vf
