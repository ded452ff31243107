// HatchDensity (thesis 5.3, A.1.3 VHatchDensity): tone by the number of
// hatches, as StippleDensity does with dots — a fly's hatch is drawn when its
// random value v exceeds L^c and L is no brighter than `threshold`. With
// `cross`, the two-threshold rule of 5.3: of those flies, the ones lit no
// brighter than `threshold2` get the second hatch too, so dark areas are
// cross-hatched, middle tones single-hatched and highlights left empty.
#include "styles/hatch_base.h"
#include "styles/stipple_shading.h"

namespace vf {
namespace {

class HatchDensity : public HatchBase {
 public:
  HatchDensity(Params& p, const BuildContext& c) : HatchBase(p, c) {
    power_ = p.getDouble("power", 1.0, "c in f(x) = x^c; higher = more dark areas");
    threshold_ = p.getDouble("threshold", 1.0, "t: flies lit brighter than this get no hatch");
    threshold2_ = p.getDouble("threshold2", 0.5, "cross-hatching: flies lit no brighter than this get the second hatch too");
    if (c.documenting) return;
    if (!(power_ > 0 && power_ <= 64)) p.fail("power", "'power' must be in (0, 64]");
    if (!(threshold_ >= 0 && threshold_ <= 1)) p.fail("threshold", "'threshold' must be in 0..1");
    if (!(threshold2_ >= 0 && threshold2_ <= 1)) p.fail("threshold2", "'threshold2' must be in 0..1");
  }

 protected:
  int hatchesFor(const SwarmInView& in, size_t fly, double light) const override {
    if (light > threshold_ || !densityStippleKeeps(in.swarm.random[fly], light, power_)) return 0;
    return cross_ && light <= threshold2_ ? 2 : 1;
  }

 private:
  double power_ = 1.0, threshold_ = 1.0, threshold2_ = 0.5;
};

}  // namespace

VF_REGISTER_VISUALISER(HatchDensity, "HatchDensity", "hatches drawn when v > L^c; two thresholds for cross-hatching (5.3)");

}  // namespace vf
