// SilhouetteIsodepth (thesis 5.3.4, eq 5.24, A.1.3 VSilhouetteIsodepth): the
// cheap contour — lines of constant depth, d = n × e / |n × e|, from the
// flies near the silhouette. Close to true contours where the silhouette
// lies in a plane facing the viewer, sketchy elsewhere (figure 5.21); with a
// threshold of 1 every visible fly gets one and it becomes a hatching
// pattern (figure 5.22).
#include "styles/contour_base.h"

namespace vf {
namespace {

class SilhouetteIsodepth : public ContourBase {
 public:
  SilhouetteIsodepth(Params& p, const BuildContext& c) : ContourBase(p, c, HatchSettings::Direction::IsoDepth) {}
};

}  // namespace

VF_REGISTER_VISUALISER(SilhouetteIsodepth, "SilhouetteIsodepth", "iso-depth contour lines, d = n x e (5.3.4, eq 5.24)");

}  // namespace vf
