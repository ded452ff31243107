// Stipple (thesis 5.2, eq 5.5, A.1.3 VStipple): a dot of one size for every
// fly the view shows, its tone from the diffuse light L. "ink" shading mixes
// the swarm's colour towards the paper as L rises (tone = 1 − L, the model of
// eq 5.7); "diffuse" darkens the colour by L, which with large dots gives the
// point-based surface rendering of figure 5.5(a).
#include "styles/mark_size.h"
#include "styles/stipple_shading.h"
#include "styles/visualiser.h"

namespace vf {
namespace {

class Stipple : public Visualiser {
 public:
  Stipple(Params& p, const BuildContext& c) {
    size_ = MarkSize::read(p, "size", "0.35 spacing", "dot radius: points, \"N mm\", \"N pt\" or \"N spacing\" (of σ′ on the page)");
    const std::string shade = p.getString("shade", "ink", "\"ink\": colour fades to the paper as light rises; \"diffuse\": colour x light");
    cull_ = p.getBool("cull_back_faces", true, "drop flies facing away from the eye (unfiltered swarms)");
    if (c.documenting) return;
    if (shade != "ink" && shade != "diffuse") p.fail("shade", "'shade' must be \"ink\" or \"diffuse\", got \"" + shade + "\"");
    diffuse_ = shade == "diffuse";
  }

  void draw(const SwarmInView& in, MarkList& out) const override {
    const float r = float(size_.points(in));
    if (r < kMinDotRadius) return;
    const Colour paper = in.view.page.background.a > 0 ? in.view.page.background : Colour{1, 1, 1, 1};
    drawShownFlies(in, cull_, r, out, [&](const ShownFly& f, MarkList& part) {
      const FlooredDot dot = printFloor(r, in.view.page.minDot, in.swarm.random[f.index]);
      if (!dot.keep) return;
      const double l = in.view.light.diffuse(f.normal, f.position, in.view.camera);
      part.dot(float(f.x), float(f.y), float(dot.radius), diffuse_ ? diffuseTone(in.style.colour, l) : inkTone(in.style.colour, paper, l),
              float(f.depth), uint32_t(f.index));
    });
  }

 private:
  MarkSize size_;
  bool cull_ = true, diffuse_ = false;
};

}  // namespace

VF_REGISTER_VISUALISER(Stipple, "Stipple", "dots of one size shaded by diffuse light (5.2, eq 5.5)");

}  // namespace vf
