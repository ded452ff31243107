// SilhouetteFollow (thesis 5.3.4, eqs 5.17-5.23, A.1.3 VSilhouetteFollow):
// contours traced along the direction that keeps n·e = 0, from the
// curvature of the volume blurred at `scale` voxels, recomputed at every
// point of the trace. `constant_width` selects contour flies by τ, their
// estimated distance to the contour (eq 5.23, from the Curvature step's
// per-fly curvature), instead of by n·e, so contours come out about equally
// wide in flat and curved parts (figure 5.20).
#include "styles/contour_base.h"

namespace vf {
namespace {

class SilhouetteFollow : public ContourBase {
 public:
  SilhouetteFollow(Params& p, const BuildContext& c) : ContourBase(p, c, HatchSettings::Direction::Silhouette) {
    constantWidth_ = p.getBool("constant_width", false, "select contour flies by tau (eq 5.23, needs a Curvature step) instead of n.e");
    scale_ = p.getDouble("scale", 1.5, "Gaussian blur (voxels) for the curvature along the trace (method = \"flies\", and the data-box cuts)");
    const std::string method = p.getString("method", "volume", "\"volume\": contours traced on the volume's field where f = iso and grad f . e = 0, seeded at the flies nearest them, hidden point by point (docs/contours.md); \"flies\": pieces traced from each contour fly (the thesis)");
    stepMm_ = p.getDouble("step_mm", 0.3, "method = \"volume\": trace step on the page, mm");
    fieldScale_ = p.getDouble("field_scale", 0.0, "method = \"volume\": Gaussian blur (voxels) of the field the contour is traced on (its B-spline); 0 = the volume itself, unblurred (its interpolating Catmull-Rom cubic)");
    minJumpMm_ = p.getDouble("min_jump_mm", 1.0, "method = \"volume\": draw an outline only where the surface seen just past it lies this much deeper (page mm) or nothing does; 0 = also the rims of sub-voxel bumps");
    traced_ = method == "volume";
    if (c.documenting) return;
    if (method != "volume" && method != "flies") p.fail("method", "'method' must be \"volume\" or \"flies\"");
    if (!(stepMm_ >= 0.02 && stepMm_ <= 5)) p.fail("step_mm", "'step_mm' must be 0.02..5 mm");
    if (!(minJumpMm_ >= 0 && minJumpMm_ <= 100)) p.fail("min_jump_mm", "'min_jump_mm' must be 0..100 mm");
    if (!(fieldScale_ >= 0 && fieldScale_ <= 8)) p.fail("field_scale", "'field_scale' must be 0..8 voxels");
    if (!(scale_ >= 0 && scale_ <= 16)) p.fail("scale", "'scale' must be 0..16 voxels");
  }
};

}  // namespace

VF_REGISTER_VISUALISER(SilhouetteFollow, "SilhouetteFollow", "contours that keep n.e = 0 by curvature (5.3.4, eq 5.22); constant width by tau");

}  // namespace vf
