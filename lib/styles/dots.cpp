// Dots: every fly the view shows as a plain round dot of one size — the
// honest minimal visualiser beside the thesis's stipple shadings (5.2). When
// the swarm filters, only the flies the visibility stage saw are drawn;
// otherwise back faces (n·e ≤ 0, thesis 5.1) are culled here. With the
// swarm's depth test on, dots are drawn far to near so nearer ones cover
// farther (composition, output/compose.h). With peeling ([swarm.visibility] layers >= 2), `behind_opacity`
// also draws the flies on the surfaces behind the first, faintly — the
// thesis's suggestion of separating flies by how many surfaces occlude them.
#include "styles/visualiser.h"
#include "volume/volume.h"

namespace vf {
namespace {

class Dots : public Visualiser {
 public:
  Dots(Params& p, const BuildContext& c) {
    radius_ = p.getDouble("radius", 0.6, "dot radius in points (1/72 inch)");
    cull_ = p.getBool("cull_back_faces", true, "drop flies whose normal faces away from the eye (unfiltered swarms)");
    behind_ = p.getDouble("behind_opacity", 0.0, "opacity of flies on peeled surfaces behind the first (needs layers >= 2); 0 = not drawn");
    if (c.documenting) return;
    if (!(radius_ > 0.0)) p.fail("radius", "'radius' must be positive");
    if (!(behind_ >= 0.0 && behind_ <= 1.0)) p.fail("behind_opacity", "'behind_opacity' must be in 0..1");
  }

  void draw(const SwarmInView& in, MarkList& out) const override {
    Colour faint = in.style.colour;
    faint.a *= behind_;
    const float r = float(radius_);
    if (!in.filtered() || behind_ == 0.0) {
      drawShownFlies(in, cull_, radius_, out, [&](const ShownFly& f, MarkList& part) {
        part.dot(float(f.x), float(f.y), r, in.style.colour, float(f.depth), uint32_t(f.index));
      });
      return;
    }
    const Swarm& s = in.swarm;
    const Camera& cam = in.view.camera;
    for (size_t i = 0; i < s.size(); ++i) {
      const uint8_t layer = in.layer(i);
      const bool behind = layer >= 2 && layer != kOccludedDeeper;
      if (layer != 1 && !behind) continue;
      const auto q = cam.project(Vec3d(s.position[i]));
      if (!q.inFront || q.x < -radius_ || q.y < -radius_ || q.x > cam.pageWidth() + radius_ ||
          q.y > cam.pageHeight() + radius_)
        continue;
      out.dot(float(q.x), float(q.y), r, behind ? faint : in.style.colour, float(q.depth), uint32_t(i));
    }
  }

 private:
  double radius_ = 0.6, behind_ = 0.0;
  bool cull_ = true;
};

}  // namespace

VF_REGISTER_VISUALISER(Dots, "Dots", "plain round dots; the filter's visible flies, or back faces culled");

}  // namespace vf
