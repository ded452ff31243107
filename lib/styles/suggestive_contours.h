// Suggestive contours (DeCarlo, Finkelstein, Rusinkiewicz & Santella 2003):
// the lines where the surface, seen from the eye, would turn into an
// occluding contour under a small change of view. At a point with unit
// normal n and the unit vector e towards the eye (perspective: towards the
// eye point from p), w = e − (e·n) n is the view direction projected onto
// the tangent plane and κr = (wᵀ G w) / (wᵀ w) the radial curvature, the
// normal curvature along w, from the geometry tensor G = −P H P / |g| of
// surface/curvature.h (positive where convex). Suggestive contours are the
// zeros of κr where its derivative along w is positive (DwKr > 0: n·e has a
// local minimum along w there, a contour "almost" happens), on the part of
// the surface facing the eye.
//
// They are traced like SilhouetteFollow's outlines (styles/contour_tracer.h)
// with κr as the second condition, on the cubic B-spline of the volume
// blurred at the visualiser's `scale` (κr is a second derivative: on the
// unblurred Catmull-Rom cubic, whose Hessian jumps across cell faces, its
// zeros are voxel noise), and every traced point is kept only when
//   - it faces the eye (n·e > 0),
//   - it is not seen straight on: the angle between n and e is above
//     `minAngleDeg` (DeCarlo's θc; at n ∥ e, w vanishes and κr's direction
//     is undefined),
//   - DwKr is positive and strong: DŵKr ≥ `threshold`, ŵ the unit w, in
//     1/window² (the window's longest side is 1), i.e. relative to the size
//     of the data box as DeCarlo's t_d is relative to the model, so the same
//     shape gives the same strengths at any scan resolution (the torus
//     phantom's suggestive contours have 3..45, the phantom head's eye
//     sockets, nose and mouth 60..900);
//   - the view sees it: contourPointsSeen (styles/contour_visibility.h), the
//     test the traced outlines use, with no minimum depth jump (a suggestive
//     contour lies inside the picture, in front of its own surface).
// The kept runs are projected, chained and drawn as strokes; strokes
// under 6 trace steps are dropped as specks.
#pragma once
#include <cstddef>

#include "core/geometry.h"
#include "styles/contour_tracer.h"
#include "styles/drawing.h"
#include "surface/curvature.h"
#include "view/camera.h"

namespace vf {

struct SwarmInView;

// κr and what it is built from at one point.
struct RadialCurvature {
  double kr = 0.0;      // 1/window, positive where convex along w
  Vec3d n{0.0};         // unit outward normal, −g/|g|
  Vec3d w{0.0};         // e − (e·n) n (not normalised; |w| = sin of the angle between n and e)
  double ne = 0.0;      // n·e
  bool valid = false;   // false where the gradient vanishes
};

// κr at p from the field's derivatives there. Seen straight on (|w| below
// 1e-6) κr is the mean curvature, the average over the directions w could
// take, so a face-on point is no spurious zero.
RadialCurvature radialCurvature(const Camera& cam, const Vec3d& p, const FieldDerivatives& d);

// κr = 0 as a ContourCondition. Its gradient is by central differences of
// κr over `h` (window units) along the three axes, 6 evaluations of `field`:
// the analytic gradient needs the field's third derivatives, which the
// B-spline reconstruction gives only as a piecewise-constant (discontinuous)
// term and CurvatureField does not provide; its Hessian is continuous, so
// differences over a quarter voxel are smooth and accurate enough for the
// Newton corrector and the tangent ∇f × ∇κr.
ContourCondition radialCurvatureCondition(const Camera& cam, ContourField field, double h);

struct SuggestiveContourSettings {
  double threshold = 10.0;    // DŵKr, 1/window² (see above)
  double minAngleDeg = 15.0;  // θc, degrees between n and e
  double stepMm = 0.3;        // predictor step on the page
  double scale = 1.5;         // Gaussian blur of the traced field, voxels (> 0)
  float width = 0.5f;         // points
};

struct SuggestiveContourStats {
  size_t seeds = 0, curves = 0, points = 0;
  size_t kept = 0;        // points passing facing, angle and strength
  size_t seenPoints = 0;  // of those, the ones the view sees
  size_t strokes = 0;     // drawn
  double lengthPt = 0.0;  // drawn length on the page, points
};

SuggestiveContourStats drawSuggestiveContours(const SwarmInView& in, const SuggestiveContourSettings& s, MarkList& out);

}  // namespace vf
