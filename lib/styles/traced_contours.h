// SilhouetteFollow's default (method = "volume"): occluding contours traced
// on the volume's own field (styles/contour_tracer.h) from seeds at the
// flies nearest the contour, tested point by point against the view
// (styles/contour_visibility.h), drawn as the runs the view sees and chained
// into long strokes. Unlike pieces traced from the flies, a curve once
// seeded runs on wherever the surface does: a rib a few voxels thick with
// only a few flies across it still gets a continuous outline.
#pragma once
#include "core/colour.h"
#include "styles/drawing.h"

namespace vf {

struct SwarmInView;

struct TracedContourSettings {
  double threshold = 0.4;      // seed flies: n·e below this (or τ below this many spacings)
  bool constantWidth = false;  // seeds by τ (eq 5.23) instead of n·e
  double stepMm = 0.3;         // predictor step on the page
  double fieldScale = 0.0;     // blur of the traced field, voxels; 0 = the volume's own Catmull–Rom cubic
  float width = 0.5f;          // points
  bool seedCells = true;       // also seed at the volume's cells the contour crosses (styles/contour_seeds.h)
  double minJumpMm = 1.0;      // page mm (styles/contour_visibility.h, ContourSight::minJump)
  double minLengthMm = 0.5;    // strokes shorter than this on the page are not drawn (specks)
};

struct TracedContourStats {
  size_t seeds = 0, curves = 0, points = 0, seenPoints = 0;
};

TracedContourStats drawTracedContours(const SwarmInView& in, const TracedContourSettings& s, MarkList& out);

}  // namespace vf
