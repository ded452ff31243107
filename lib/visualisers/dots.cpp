// Dots: every fly the view shows as a plain round dot of one size — the
// honest minimal visualiser beside the thesis's stipple shadings (5.2). When
// the swarm filters, only the flies the visibility stage saw are drawn;
// otherwise back faces (n·e ≤ 0, thesis 5.1) are culled here. With the
// swarm's depth test on, dots are drawn far to near so nearer ones cover
// farther.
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
    if (!c.documenting && !(radius_ > 0.0)) p.fail("radius", "'radius' must be positive");
  }

  void draw(const SwarmInView& in, Layer& out) const override {
    const Swarm& s = in.swarm;
    const Camera& cam = in.view.camera;
    struct Item { float x, y; double depth; };
    std::vector<Item> items;
    items.reserve(s.size());
    for (size_t i = 0; i < s.size(); ++i) {
      const Vec3d p(s.position[i]);
      if (in.filtered()) {
        if (!in.visible(i)) continue;
      } else if (cull_ && Vec3d(s.normal[i]).dot(cam.toEye(p)) <= 0.0) {
        continue;
      }
      const auto q = cam.project(p);
      if (!q.inFront || q.x < -radius_ || q.y < -radius_ || q.x > cam.pageWidth() + radius_ ||
          q.y > cam.pageHeight() + radius_)
        continue;
      items.push_back({float(q.x), float(q.y), q.depth});
    }
    if (in.style.depthTest)
      std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.depth > b.depth; });
    out.dots.reserve(out.dots.size() + items.size());
    for (const auto& it : items) out.dots.push_back({it.x, it.y, float(radius_), in.style.colour});
  }

 private:
  double radius_ = 0.6;
  bool cull_ = true;
};

}  // namespace

VF_REGISTER_VISUALISER(Dots, "Dots", "plain round dots; the filter's visible flies, or back faces culled");

}  // namespace vf
