// Dots: every visible, front-facing fly as a plain round dot of one size —
// the honest minimal visualiser until the thesis's stipple shadings (5.2)
// arrive. Back faces (n·e ≤ 0, thesis 5.1) are culled; with the swarm's
// depth test on, dots are drawn far to near so nearer ones cover farther.
#include <algorithm>
#include <numeric>

#include "render/camera.h"
#include "swarm/plugin.h"
#include "volume/volume.h"

namespace vf {
namespace {

class Dots : public Visualiser {
 public:
  Dots(Params& p, const BuildContext& c) {
    radius_ = p.getDouble("radius", 0.6, "dot radius in points (1/72 inch)");
    cull_ = p.getBool("cull_back_faces", true, "drop flies whose normal faces away from the eye");
    if (!c.documenting() && !(radius_ > 0.0)) p.fail("radius", "'radius' must be positive");
  }

  void draw(const Swarm& s, const Volume&, const Camera& cam, Layer& out) const override {
    struct Item { float x, y; double depth; };
    std::vector<Item> items;
    items.reserve(s.size());
    for (size_t i = 0; i < s.size(); ++i) {
      if (!s.visible[i]) continue;
      const Vec3d p(s.position[i]);
      if (cull_ && Vec3d(s.normal[i]).dot(cam.toEye(p)) <= 0.0) continue;
      const auto q = cam.project(p);
      if (!q.inFront || q.x < -radius_ || q.y < -radius_ || q.x > cam.pageWidth() + radius_ ||
          q.y > cam.pageHeight() + radius_)
        continue;
      items.push_back({float(q.x), float(q.y), q.depth});
    }
    if (s.depthTest)
      std::stable_sort(items.begin(), items.end(), [](const Item& a, const Item& b) { return a.depth > b.depth; });
    out.dots.reserve(out.dots.size() + items.size());
    for (const auto& it : items) out.dots.push_back({it.x, it.y, float(radius_), s.colour});
  }

 private:
  double radius_ = 0.6;
  bool cull_ = true;
};

}  // namespace

VF_REGISTER_VISUALISER(Dots, "Dots", "plain round dots, back faces culled (minimal stippling)");

}  // namespace vf
