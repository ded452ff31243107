// StippleDensity (thesis 5.2.2, eq 5.9, A.1.3 VStippleDensity): tone by the
// number of dots. Every dot has one size; a fly is drawn only when its own
// random value v (fixed per fly, so a picture does not flicker between
// views) exceeds f(L) = L^c, and never when L is above the threshold t.
// With the swarm's filter off this gives the transparent surfaces of
// figure 5.11.
#include "styles/mark_size.h"
#include "styles/stipple_shading.h"
#include "styles/stipple_tone.h"
#include "styles/visualiser.h"

namespace vf {
namespace {

class StippleDensity : public Visualiser {
 public:
  StippleDensity(Params& p, const BuildContext& c) {
    size_ = MarkSize::read(p, "size", "0.35 spacing", "dot radius: points, \"N mm\", \"N pt\" or \"N spacing\" (of σ′ on the page)");
    tone_.read(p, c, 1.0, "c in f(x) = x^c; higher = more dark areas");
  }

  std::string fewMarksHint() const override {
    return "a fly is drawn where its random value exceeds L^power and L is at most 'threshold': raise 'threshold', lower 'power', or light the surface less ([light])";
  }
  void draw(const SwarmInView& in, MarkList& out) const override {
    const float r = float(size_.points(in));
    if (r < kMinDotRadius) return;
    const Swarm& s = in.swarm;
    forEachShownFly(in, tone_.cull, r, [&](const ShownFly& f) {
      const double l = in.view.light.diffuse(f.normal, f.position, in.view.camera);
      if (l > tone_.threshold || !densityStippleKeeps(s.random[f.index], l, tone_.power)) return;
      const FlooredDot dot = printFloor(r, in.view.page.minDot, s.random[f.index]);
      if (dot.keep) out.dot(float(f.x), float(f.y), float(dot.radius), in.style.colour, float(f.depth), uint32_t(f.index));
    });
  }

 private:
  MarkSize size_;
  StippleTone tone_;
};

}  // namespace

VF_REGISTER_VISUALISER(StippleDensity, "StippleDensity", "tone by dot density, drawn when v > L^c (5.2.2, eq 5.9)");

}  // namespace vf
