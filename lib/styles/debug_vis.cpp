// DebugVis (thesis A.1.3 VDebugVis, B.1.2): the smoothed cross-field made
// visible — at every fly the view shows, its two directions d1, d2 as a pair
// of short lines centred on it, and the fly as a dot coloured by its field
// reliability ρ (red 0 … blue 1, eq 5.11). In `shading` mode it draws the
// simple non-photorealistic shading of the prototype instead: d1 where the
// light is below `threshold`, d2 where it is below `threshold2`, no dots.
#include <algorithm>

#include "styles/mark_size.h"
#include "styles/stipple_shading.h"
#include "styles/visualiser.h"

namespace vf {
namespace {

class DebugVis : public Visualiser {
 public:
  DebugVis(Params& p, const BuildContext& c) {
    drawD1_ = p.getBool("draw_d1", true, "draw the first direction");
    drawD2_ = p.getBool("draw_d2", true, "draw the second direction");
    shading_ = p.getBool("shading", false, "draw d1 below `threshold` and d2 below `threshold2` of the light, no dots");
    threshold_ = p.getDouble("threshold", 0.8, "shading: d1 drawn where L < this");
    threshold2_ = p.getDouble("threshold2", 0.4, "shading: d2 drawn where L < this");
    length_ = p.getDouble("length", 0.8, "line length in particle spacings");
    width_ = MarkSize::read(p, "width", "0.2 pt", "line width: points, \"N mm\", \"N pt\" or \"N spacing\"");
    dot_ = MarkSize::read(p, "dot", "0.15 spacing", "radius of the reliability dot");
    if (c.documenting) return;
    if (!(length_ > 0 && length_ <= 100)) p.fail("length", "'length' must be in (0, 100] spacings");
    if (!(threshold_ >= 0 && threshold_ <= 1)) p.fail("threshold", "'threshold' must be in 0..1");
    if (!(threshold2_ >= 0 && threshold2_ <= 1)) p.fail("threshold2", "'threshold2' must be in 0..1");
  }

  std::vector<FieldNeed> needs() const override { return {{"d1", "DebugVis"}, {"d2", "DebugVis"}}; }

  void draw(const SwarmInView& in, MarkList& out) const override {
    const Swarm& s = in.swarm;
    s.require("d1", "DebugVis");
    s.require("d2", "DebugVis");
    const bool rho = s.rho.filled();
    const Camera& cam = in.view.camera;
    const double half = 0.5 * length_ * in.spacing;
    const float w = float(width_.points(in)), r = float(dot_.points(in));
    std::vector<PagePoint> line(2);
    forEachShownFly(in, true, 0.0, [&](const ShownFly& f) {
      const double l = in.view.light.diffuse(f.normal, f.position, cam);
      auto segment = [&](const Vec3f& d, const Colour& c) {
        const Vec3d dd(d);
        const auto a = cam.project(f.position - dd * half), b = cam.project(f.position + dd * half);
        line[0] = {float(a.x), float(a.y)};
        line[1] = {float(b.x), float(b.y)};
        out.stroke(line, w, c, float(f.depth));
      };
      if (shading_) {
        if (drawD1_ && l < threshold_) segment(s.d1[f.index], in.style.colour);
        if (drawD2_ && l < threshold2_) segment(s.d2[f.index], in.style.colour);
        return;
      }
      if (drawD1_) segment(s.d1[f.index], in.style.colour);
      if (drawD2_) segment(s.d2[f.index], Colour{0.5, 0.5, 0.5, in.style.colour.a});
      const double q = rho ? std::clamp(double(s.rho[f.index]), 0.0, 1.0) : 1.0;
      if (r >= kMinDotRadius) out.dot(float(f.x), float(f.y), r, Colour{0.85 * (1 - q), 0.15, 0.85 * q, 1}, float(f.depth));
    });
  }

 private:
  bool drawD1_ = true, drawD2_ = true, shading_ = false;
  double threshold_ = 0.8, threshold2_ = 0.4, length_ = 0.8;
  MarkSize width_, dot_;
};

}  // namespace

VF_REGISTER_VISUALISER(DebugVis, "DebugVis", "the cross-field d1/d2 as line pairs, flies coloured by reliability; shading mode (A.1.3)");

}  // namespace vf
