// The edge of a cutaway: where a clip plane meets a swarm's iso-surface,
// traced by marching squares on the plane (half-voxel cells) and drawn as
// strokes in the swarm's colour. A medical cutaway drawing shows this edge;
// without it the cut reads as a hole. The outline of a plane is drawn only
// where the plane's cut face looks at the eye (the eye on the removed side):
// from behind, the cut face is inside the kept material. The pieces of all
// planes of a clip are joined, so each closed curve of the cut is one
// stroke, then cut where nearer surfaces hide it (styles/clip_sight.h).
#pragma once
#include <functional>
#include <vector>

#include "core/colour.h"
#include "core/geometry.h"
#include "styles/clip_sight.h"
#include "styles/drawing.h"
#include "view/view.h"

namespace vf {

class Volume;

struct CutPlane {
  Vec3d point, normal;  // window coordinates; normal unit, pointing to the removed side
};

// Polylines (window coordinates) of the plane ∩ {value = iso} where `keep`
// holds; closed loops end on their first point.
std::vector<std::vector<Vec3d>> cutOutline(const Volume& volume, double iso, const CutPlane& plane,
                                           const std::function<bool(const Vec3d&)>& keep);

// Whether the plane's cut face looks at the eye (the eye on its removed
// side); from behind, the cut face is inside the kept material.
bool cutFaceSeen(const CutPlane& plane, const Camera& camera);

// Pieces of cut outlines (cutOutline's, of one or several planes) chained end
// to end where an end of one lies within `join` (window units) of an end of
// another, whatever the turn: the planes of a wedge meet at an edge, where
// the cut's outline turns a corner. A chain whose ends meet is closed.
std::vector<std::vector<Vec3d>> joinCutPieces(std::vector<std::vector<Vec3d>> pieces, double join);

// What may hide a cut (styles/clip_sight.h).
struct CutSight {
  std::vector<CutOccluder> occluders;
  Session* session = nullptr;
  int threads = 1;
};

// Polylines on a cut (window coordinates) as strokes of `width` points, each
// cut into the runs the view sees; `straight`: the runs are straight (the
// section lining), drawn from end to end.
void drawCutLines(const std::vector<std::vector<Vec3d>>& lines, const CutSight& sight, const View& view,
                  const Colour& colour, float width, bool straight, MarkList& out);

}  // namespace vf
