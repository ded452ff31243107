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
//   hides it behind its own surface, however thin, wherever few flies lie;
// and, with a minimum depth jump, by the walk away from the eye from the
// same point: a point whose surface behind lies closer than the jump is
// the rim of a bump, not an outline.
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

// The ID-buffer test forgives own-surface cones this many particle spacings
// in front of a contour point: near an outline the surface turns away, and
// the flies just inside it lie nearer the eye than the outline itself. The
// trilinear walk, not the buffer, decides for occluders this close.
constexpr double kBufferSlackSpacings = 3.0;

struct ContourSight {
  const Volume* volume = nullptr;
  double iso = 0.0;                   // normalised
  const Camera* camera = nullptr;
  const IdBuffer* depths = nullptr;   // null: no buffer test
  double slack = 0.0;                 // window units
  const FlyDomain* domain = nullptr;
  Session* session = nullptr;         // keeps the volume's CellRanges across views
  // An outline is drawn where it occludes: the surface seen just past it
  // (along the line of sight from the point moved off the surface) lies at
  // least this much deeper (window units), or nothing lies there. 0 = every
  // point of n.e = 0, including the folds of sub-voxel bumps on a noisy
  // surface, whose outlines hide next to nothing.
  double minJump = 0.0;
  // Other surfaces that hide the points (SwarmInView::occluders): walked
  // through as the near-field check walks flies, each within its domain.
  struct Occluder {
    const Volume* volume = nullptr;
    double iso = 0.0;
    const FlyDomain* domain = nullptr;
  };
  std::vector<Occluder> occluders;
};

// Whether the ID buffer's depths show p: some pixel round its own holds
// nothing, or nothing nearer than p's depth less `slack`.
bool depthsShow(const IdBuffer& depths, const Camera& cam, const Vec3d& p, double slack);

// 1 per point the view sees, else 0; independent of `threads`.
std::vector<uint8_t> contourPointsSeen(const std::vector<Vec3d>& points, const ContourSight& s, int threads);

}  // namespace vf
