// Seeds for contours traced on the volume that the flies cannot give: the
// cells of the volume where the contour passes. A speck or a sliver smaller
// than the location lattice has no fly, or one, and no fly near its
// outline; but its surface crosses cells like any other, and in a cell the
// iso-surface crosses, the contour passes where ∇f·e changes sign among the
// corners. Burns et al. 2005 seed from such cells alone; here they come
// after the flies, for what the flies' curves have not reached.
#pragma once
#include <cstdint>
#include <memory>
#include <vector>

#include "core/geometry.h"
#include "view/camera.h"

namespace vf {

class FlyDomain;
class Session;
class Volume;

// The cells (by the linear index of their lowest corner) whose corners lie
// on both sides of `iso` (normalised): view-independent, so kept in the
// session per volume and iso-value.
struct SurfaceCells {
  double iso = 0.0;
  std::vector<uint32_t> cells;
};
std::shared_ptr<const SurfaceCells> surfaceCells(Session& session, const Volume& v, double iso, int threads);

// The centres (window units) of the surface cells inside the domain where
// the corners' central-difference gradients disagree in the sign of ∇f·e
// for this camera, in cell order; `keep(p)` may drop some (hidden ones).
std::vector<Vec3d> contourCells(const Volume& v, const SurfaceCells& cells, const Camera& cam, const FlyDomain* domain,
                                int threads);

}  // namespace vf
