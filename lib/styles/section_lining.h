// Section lining: the cut face of a clip (where the clip plane passes
// through a swarm's material) filled with parallel lines, the convention of
// anatomical cutaways and technical drawings for "this is cut". The lines are
// parallel and evenly spaced on the page, not on the plane, as a draughtsman
// rules them; a line on the page is a line on the plane (orthographic or
// perspective), so each page line is walked in fine steps, every step taken
// back to the plane along its line of sight, and the runs that lie in the
// face are kept, their ends found by bisection.
#pragma once
#include <functional>
#include <vector>

#include "core/geometry.h"
#include "styles/clip_outline.h"
#include "view/camera.h"

namespace vf {

class Volume;

struct LiningSettings {
  double spacing = 2.835;  // between neighbouring lines, page points
  double angleDeg = 45.0;  // on the page, counter-clockwise from its x axis
};

// The lines on `plane` (window coordinates) where `inFace` holds: each a
// straight run, given as points along it no farther apart than half a voxel
// (for the hidden test), its first and last on the face's edge. Steps along
// a page line cover at most a quarter voxel of the plane. Lines are placed
// at whole multiples of the spacing from the projection of plane.point, so
// they keep their place from view to view. Empty when the plane is seen
// within a degree of edge-on. Independent of `threads`.
std::vector<std::vector<Vec3d>> sectionLines(const Volume& volume, const CutPlane& plane,
                                             const std::function<bool(const Vec3d&)>& inFace, const Camera& camera,
                                             const LiningSettings& s, int threads);

}  // namespace vf
