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
    scale_ = p.getDouble("scale", 1.5, "Gaussian blur (voxels) for the curvature along the trace (method = \"flies\", the data-box cuts and the suggestive contours)");
    const std::string method = p.getString("method", "volume", "\"volume\": contours traced on the volume's field where f = iso and grad f . e = 0, seeded at the flies nearest them, hidden point by point (docs/contours.md); \"flies\": pieces traced from each contour fly (the thesis)");
    stepMm_ = p.getDouble("step_mm", 0.3, "method = \"volume\": trace step on the page, mm");
    fieldScale_ = p.getDouble("field_scale", 0.0, "method = \"volume\": Gaussian blur (voxels) of the field the contour is traced on (its B-spline); 0 = the volume itself, unblurred (its interpolating Catmull-Rom cubic)");
    minJumpMm_ = p.getDouble("min_jump_mm", 1.0, "method = \"volume\": draw an outline only where the surface seen just past it lies this much deeper (page mm) or nothing does; 0 = also the rims of sub-voxel bumps");
    minLengthMm_ = p.getDouble("min_length_mm", 0.5, "method = \"volume\": outline strokes shorter than this on the page (mm) are not drawn: a stroke under half a millimetre reads as a dot, the outline of a speck of noise; 0 = all");
    seedCells_ = p.getBool("seed_cells", true, "method = \"volume\": besides the flies, seed contours at the volume's cells they cross, so specks and slivers with no fly of their own get outlines");
    traced_ = method == "volume";
    suggestive_ = p.getBool("suggestive", false, "method = \"volume\": also draw suggestive contours (DeCarlo et al. 2003): the zeros of the radial curvature where it grows along the view direction projected on the surface, traced on the volume blurred at 'scale', hidden like the outlines (docs/contours.md)");
    suggestiveThreshold_ = p.getDouble("suggestive_threshold", 10.0, "suggestive contours: keep a point where the derivative of the radial curvature along the view direction projected on the surface is at least this, in 1/window^2 (the data box's longest side is 1; a torus of tube radius 0.12 has 3..45, the head phantom's face 60..900); larger = fewer, stronger lines");
    suggestiveAngle_ = p.getDouble("suggestive_angle", 15.0, "suggestive contours: no line where the surface is seen within this many degrees of straight on (DeCarlo's theta_c)");
    suggestiveWidth_ = MarkSize::read(p, "suggestive_width", width().text(), "suggestive contours' line width (default: 'width')");
    if (c.documenting) return;
    if (method != "volume" && method != "flies") p.fail("method", "'method' must be \"volume\" or \"flies\"");
    if (!(stepMm_ >= 0.02 && stepMm_ <= 5)) p.fail("step_mm", "'step_mm' must be 0.02..5 mm");
    if (!(minLengthMm_ >= 0 && minLengthMm_ <= 1000)) p.fail("min_length_mm", "'min_length_mm' must be 0..1000 mm");
    if (!(minJumpMm_ >= 0 && minJumpMm_ <= 100)) p.fail("min_jump_mm", "'min_jump_mm' must be 0..100 mm");
    if (!(fieldScale_ >= 0 && fieldScale_ <= 8)) p.fail("field_scale", "'field_scale' must be 0..8 voxels");
    if (!(scale_ >= 0 && scale_ <= 16)) p.fail("scale", "'scale' must be 0..16 voxels");
    if (suggestive_ && !traced_) p.fail("suggestive", "'suggestive' needs method = \"volume\" (the curves are traced on the volume's field)");
    if (suggestive_ && !(scale_ > 0)) p.fail("scale", "'suggestive' needs 'scale' > 0: the radial curvature is traced on the volume blurred at 'scale' voxels");
    if (!(suggestiveThreshold_ >= 0 && suggestiveThreshold_ <= 1e5)) p.fail("suggestive_threshold", "'suggestive_threshold' must be 0..100000 (1/window^2)");
    if (!(suggestiveAngle_ >= 0 && suggestiveAngle_ < 90)) p.fail("suggestive_angle", "'suggestive_angle' must be in [0, 90) degrees");
  }
};

}  // namespace

VF_REGISTER_VISUALISER(SilhouetteFollow, "SilhouetteFollow", "contours that keep n.e = 0 by curvature (5.3.4, eq 5.22); constant width by tau");

}  // namespace vf
