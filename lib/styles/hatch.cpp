// Hatch (thesis 5.3, A.1.3 VHatch): a hatch traced from every fly the view
// shows, along one preferred direction or the smoothed cross-field, coloured
// by the diffuse light (ink fading to the paper as the light rises, as
// Stipple's "ink" shading); with `cross`, the second direction as well.
#include "styles/hatch_base.h"

namespace vf {
namespace {

class Hatch : public HatchBase {
 public:
  Hatch(Params& p, const BuildContext& c) : HatchBase(p, c) {}

 protected:
  int hatchesFor(const SwarmInView&, size_t, double) const override { return cross_ ? 2 : 1; }
};

}  // namespace

VF_REGISTER_VISUALISER(Hatch, "Hatch", "hatches traced over the surface, one direction or the field; cross-hatching (5.3)");

}  // namespace vf
