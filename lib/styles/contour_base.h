// What SilhouetteFollow and SilhouetteIsodepth share (thesis 5.3.4, A.1.3):
// contours are hatches drawn only from the flies the view sees near the
// silhouette — n·e below `threshold`, or with `constant_width` the
// estimated distance τ to the contour (eq 5.23) below `threshold` particle
// spacings — traced along a direction that follows the silhouette, and drawn
// flat in the swarm's colour. A contour lies where the surface turns away, so
// half the flies around it face away from the eye; each segment is therefore
// linked to the nearest fly that faces the eye and drawn when the view sees
// that fly.
#pragma once
#include "styles/hatch_tracer.h"
#include "styles/mark_size.h"
#include "styles/visualiser.h"

namespace vf {

class ContourBase : public Visualiser {
 public:
  ContourBase(Params& p, const BuildContext& c, HatchSettings::Direction direction);
  void draw(const SwarmInView& in, MarkList& out) const override;
  bool testsPointsInView() const override { return traced_; }
  bool drawsOutlines() const override { return true; }
  std::string fewMarksHint() const override;

 protected:
  double scale_ = 1.5;  // blur for curvature along the trace (SilhouetteFollow)
  bool constantWidth_ = false;
  // SilhouetteFollow, method = "volume": contours traced on the volume's
  // field (styles/traced_contours.h) instead of pieces from the flies.
  bool traced_ = false;
  double stepMm_ = 0.3;
  double fieldScale_ = 0.0;
  double minJumpMm_ = 1.0;
  double minLengthMm_ = 0.5;
  // Suggestive contours (method = "volume"; styles/suggestive_contours.h).
  bool suggestive_ = false;
  double suggestiveThreshold_ = 10.0;
  double suggestiveAngle_ = 15.0;
  MarkSize suggestiveWidth_;
  const MarkSize& width() const { return width_; }
  bool seedCells_ = true;

 private:
  HatchSettings::Direction direction_;
  HatchSettings settings_;
  double threshold_ = 0.4;
  double spacing_ = 0.0;
  bool chain_ = true;
  bool snap_ = true;
  bool cuts_ = true;  // SilhouetteFollow: the outline where the data box cuts the surface
  MarkSize width_;

  // The thesis's pieces traced from the flies (method = "flies"), chained;
  // with `cutsOnly` only the outlines where the data box cuts the surface
  // (`cuts`), which the traced contours stop at.
  void drawFromFlies(const SwarmInView& in, MarkList& out, bool cutsOnly) const;
};

}  // namespace vf
