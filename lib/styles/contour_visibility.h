// Which points of a traced contour the view sees. A contour point lies
// where the line of sight grazes its surface, so it is no fly the
// visibility stage labelled; it is tested on its own, two ways:
// - against the view's ID buffer (when the swarm filters): hidden when every
//   pixel round its own holds a cone nearer than its depth by more than a
//   slack, so surfaces of other swarms in its group hide it as they hide
//   flies, and an empty pixel beside it (the background past an outline)
//   keeps it seen;
// - by the trilinear walk the near-field check uses, towards the eye from
//   the point moved half a voxel off the surface along its outward normal
//   (the grazing ray would otherwise start inside a convex outline's own
//   material), through its own iso-surface within the swarm's domain: this
//   hides it behind its own surface, however thin, wherever few flies lie.
#pragma once
#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "view/camera.h"

namespace vf {

class FlyDomain;
class Session;
class Volume;
struct IdBuffer;

struct ContourSight {
  const Volume* volume = nullptr;
  double iso = 0.0;                   // normalised
  const Camera* camera = nullptr;
  const IdBuffer* depths = nullptr;   // null: no buffer test
  double slack = 0.0;                 // window units
  const FlyDomain* domain = nullptr;
  Session* session = nullptr;         // keeps the volume's CellRanges across views
};

// 1 per point the view sees, else 0; independent of `threads`.
std::vector<uint8_t> contourPointsSeen(const std::vector<Vec3d>& points, const ContourSight& s, int threads);

}  // namespace vf
