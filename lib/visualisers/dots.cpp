// Dots: every fly the view shows as a plain round dot of one size — the
// honest minimal visualiser beside the thesis's stipple shadings (5.2). When
// the swarm filters, only the flies the visibility stage saw are drawn;
// otherwise back faces (n·e ≤ 0, thesis 5.1) are culled here. With the
// swarm's depth test on, dots are drawn far to near so nearer ones cover
// farther. With peeling ([swarm.visibility] layers >= 2), `behind_opacity`
// also draws the flies on the surfaces behind the first, faintly — the
// thesis's suggestion of separating flies by how many surfaces occlude them.
#include <algorithm>

#include "visualisers/visualiser.h"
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

  void draw(const SwarmInView& in, Layer& out) const override {
    const Swarm& s = in.swarm;
    const Camera& cam = in.view.camera;
    struct Item { float x, y; double depth; bool behind; };
    std::vector<Item> items;
    items.reserve(s.size());
    for (size_t i = 0; i < s.size(); ++i) {
      const Vec3d p(s.position[i]);
      bool behind = false;
      if (in.filtered()) {
        const uint8_t layer = in.layer(i);
        behind = layer >= 2 && layer != kOccludedDeeper;
        if (layer != 1 && !(behind && behind_ > 0.0)) continue;
      } else if (cull_ && Vec3d(s.normal[i]).dot(cam.toEye(p)) <= 0.0) {
        continue;
      }
      const auto q = cam.project(p);
      if (!q.inFront || q.x < -radius_ || q.y < -radius_ || q.x > cam.pageWidth() + radius_ ||
          q.y > cam.pageHeight() + radius_)
        continue;
      items.push_back({float(q.x), float(q.y), q.depth, behind});
    }
    if (in.style.depthTest)
      std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.depth > b.depth; });
    out.dots.reserve(out.dots.size() + items.size());
    Colour faint = in.style.colour;
    faint.a *= behind_;
    for (const auto& it : items) out.dots.push_back({it.x, it.y, float(radius_), it.behind ? faint : in.style.colour});
  }

 private:
  double radius_ = 0.6, behind_ = 0.0;
  bool cull_ = true;
};

}  // namespace

VF_REGISTER_VISUALISER(Dots, "Dots", "plain round dots; the filter's visible flies, or back faces culled");

}  // namespace vf
