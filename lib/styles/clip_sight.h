// Which points of a cut (its outline, its section lining) the view sees.
// A cut lies on a clip plane, not on a surface any fly sits on, so the ID
// buffer says nothing exact about it; each point is walked towards the eye
// through the trilinear iso-surface of every occluder instead, exactly
// (view/trilinear_ray.h). A point is hidden where, within the occluder's
// domain, the ray leaves the occluder's material (value >= iso) towards the
// eye: that crossing is a surface facing the eye, which the occluder's flies
// draw. Material that reaches the domain's edge (a cut face of the occluder)
// hides nothing: a cut face is drawn open, as the flies draw it, so a
// cut-away skin hides nothing and what lies inside its cut shows.
#pragma once
#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "view/camera.h"

namespace vf {

class FlyDomain;
class Session;
class Volume;

struct CutOccluder {
  // In the scene's window (every scene volume shares the first's lattice).
  const Volume* volume = nullptr;
  double iso = 0.0;                  // normalised
  const FlyDomain* domain = nullptr; // null: everywhere
};

// 1 per point no occluder hides, else 0; independent of `threads`. The walk
// starts half a voxel towards the eye, past the point's own surface.
// `session` (may be null) keeps each volume's CellRanges across views.
std::vector<uint8_t> cutPointsSeen(const std::vector<Vec3d>& points, const std::vector<CutOccluder>& occluders,
                                   const Camera& camera, Session* session, int threads);

}  // namespace vf
