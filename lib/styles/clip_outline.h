// The edge of a cutaway: where a clip plane meets a swarm's iso-surface,
// traced by marching squares on the plane (half-voxel cells) and drawn as
// strokes in the swarm's colour. A medical cutaway drawing shows this edge;
// without it the cut reads as a hole. The outline of a plane is drawn only
// where the plane's cut face looks at the eye (the eye on the removed side):
// from behind, the cut face is inside the kept material.
#pragma once
#include <functional>
#include <vector>

#include "core/colour.h"
#include "core/geometry.h"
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

// cutOutline projected into the view as strokes of `width` points, when the
// cut face looks at the eye.
void drawCutOutline(const Volume& volume, double iso, const CutPlane& plane,
                    const std::function<bool(const Vec3d&)>& keep, const View& view, const Colour& colour,
                    float width, MarkList& out);

}  // namespace vf
