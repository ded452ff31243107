// StippleScaled (thesis 5.2.1, eqs 5.6-5.8, A.1.3 VStippleScaled): tone by
// dot size. A fly lit L gets a dot of radius S = S_max·f(L) with
// f(x) = (√3/(2π)·(1 − x))^c; flies brighter than the threshold t get none,
// as an illustrator leaves highlights white (figure 5.8). S_max defaults to
// σ′, the spacing on the page, and c to ½: then the dots of an even swarm
// leave exactly the fraction L of paper white.
#include "visualisers/mark_size.h"
#include "visualisers/stipple_shading.h"
#include "visualisers/visualiser.h"

namespace vf {
namespace {

class StippleScaled : public Visualiser {
 public:
  StippleScaled(Params& p, const BuildContext& c) {
    max_ = MarkSize::read(p, "max_size", "1 spacing", "S_max, radius of an unlit dot: points, \"N mm\", \"N pt\" or \"N spacing\" (of σ′ on the page)");
    power_ = p.getDouble("power", 0.5, "c in f(x) = (√3/(2π)(1-x))^c; higher = more contrast");
    threshold_ = p.getDouble("threshold", 1.0, "t: flies lit brighter than this get no dot");
    cull_ = p.getBool("cull_back_faces", true, "drop flies facing away from the eye (unfiltered swarms)");
    if (c.documenting) return;
    if (!(power_ > 0 && power_ <= 64)) p.fail("power", "'power' must be in (0, 64]");
    if (!(threshold_ >= 0 && threshold_ <= 1)) p.fail("threshold", "'threshold' must be in 0..1");
  }

  void draw(const SwarmInView& in, MarkList& out) const override {
    const double smax = max_.points(in);
    forEachShownFly(in, cull_, smax, [&](const ShownFly& f) {
      const double l = in.view.light.diffuse(f.normal, f.position, in.view.camera);
      if (l > threshold_) return;
      const double r = smax * scaledStippleFactor(l, power_);
      if (r < kMinDotRadius) return;
      out.dot(float(f.x), float(f.y), float(r), in.style.colour, float(f.depth));
    });
  }

 private:
  MarkSize max_;
  double power_ = 0.5, threshold_ = 1.0;
  bool cull_ = true;
};

}  // namespace

VF_REGISTER_VISUALISER(StippleScaled, "StippleScaled", "tone by dot size, S = S_max f(L) (5.2.1, eqs 5.6-5.8)");

}  // namespace vf
