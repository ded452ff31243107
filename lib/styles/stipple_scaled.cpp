// StippleScaled (thesis 5.2.1, eqs 5.6-5.8, A.1.3 VStippleScaled): tone by
// dot size. A fly lit L gets a dot of radius S = S_max·f(L) with
// f(x) = (√3/(2π)·(1 − x))^c; flies brighter than the threshold t get none,
// as an illustrator leaves highlights white (figure 5.8). S_max defaults to
// σ′, the spacing on the page, and c to ½: then the dots of an even swarm
// leave exactly the fraction L of paper white.
#include "styles/mark_size.h"
#include "styles/stipple_shading.h"
#include "styles/stipple_tone.h"
#include "styles/visualiser.h"

namespace vf {
namespace {

class StippleScaled : public Visualiser {
 public:
  StippleScaled(Params& p, const BuildContext& c) {
    max_ = MarkSize::read(p, "max_size", "1 spacing", "S_max, radius of an unlit dot: points, \"N mm\", \"N pt\" or \"N spacing\" (of σ′ on the page)");
    tone_.read(p, c, 0.5, "c in f(x) = (√3/(2π)(1-x))^c; higher = more contrast");
  }

  std::string fewMarksHint() const override {
    return "no dot is drawn where the light L is above 'threshold' or the dot would be under 0.001 pt: raise 'threshold' or 'max_size', or light the surface less ([light])";
  }
  void draw(const SwarmInView& in, MarkList& out) const override {
    const double smax = max_.points(in);
    drawShownFlies(in, tone_.cull, smax, out, [&](const ShownFly& f, MarkList& part) {
      const double l = in.view.light.diffuse(f.normal, f.position, in.view.camera);
      if (l > tone_.threshold) return;
      const double r = smax * scaledStippleFactor(l, tone_.power);
      if (r < kMinDotRadius) return;
      const FlooredDot dot = printFloor(r, in.view.page.minDot, in.swarm.random[f.index]);
      if (dot.keep) part.dot(float(f.x), float(f.y), float(dot.radius), in.style.colour, float(f.depth), uint32_t(f.index));
    });
  }

 private:
  MarkSize max_;
  StippleTone tone_;
};

}  // namespace

VF_REGISTER_VISUALISER(StippleScaled, "StippleScaled", "tone by dot size, S = S_max f(L) (5.2.1, eqs 5.6-5.8)");

}  // namespace vf
