// SplatCones (thesis A.1.3 VSplatCones, B.1.2): draws the cones the
// hidden-surface filter splats, each in its own colour, far to near — the
// otherwise invisible ID buffer, for judging radius and length by eye. With
// no parameters it matches the swarm's filter (its cone radius, length and
// triangle count in this view); giving radius, length or triangles shows
// what another setting would splat. Each cone is drawn as the outline of its
// base fan: under an orthographic camera the apex projects inside the base,
// so that outline is the cone's whole footprint.
#include <cmath>

#include "core/random.h"
#include "view/visibility.h"
#include "styles/visualiser.h"
#include "volume/volume.h"

namespace vf {
namespace {

class SplatCones : public Visualiser {
 public:
  SplatCones(Params& p, const BuildContext& c) {
    radius_ = p.getDouble("radius", 0.0, "cone radius in particle spacings; 0 = the swarm's filter");
    length_ = p.getDouble("length", 0.0, "cone length in particle spacings; 0 = the swarm's filter");
    triangles_ = int(p.getInt("triangles", 0, 0, 64, "triangles per cone; 0 = the swarm's filter"));
    alpha_ = p.getDouble("opacity", 1.0, "opacity of every cone, 0..1");
    if (c.documenting) return;
    if (radius_ < 0) p.fail("radius", "'radius' must not be negative");
    if (length_ < 0) p.fail("length", "'length' must not be negative");
    if (triangles_ != 0 && (triangles_ < 3 || triangles_ > 64)) p.fail("triangles", "'triangles' must be 0 or 3..64");
    if (!(alpha_ > 0 && alpha_ <= 1)) p.fail("opacity", "'opacity' must be in (0, 1]");
  }

  void draw(const SwarmInView& in, MarkList& out) const override {
    const Swarm& s = in.swarm;
    const Camera& cam = in.view.camera;
    ConeShape cone = in.cone;
    if (cone.radius <= 0 || radius_ > 0 || length_ > 0 || triangles_ > 0) {
      FilterSettings f;
      f.radius = radius_;
      f.length = length_;
      f.triangles = triangles_ > 0 ? triangles_ : (in.cone.radius > 0 ? in.cone.triangles : f.triangles);
      cone = coneFor(f, particleSpacing(s));
      if (cone.radius <= 0) return;
    }
    const uint64_t stream = streamId("SplatCones", 0);
    std::vector<Vec3d> base;
    std::vector<PagePoint> outline;
    for (size_t i = 0; i < s.size(); ++i) {
      const Vec3d p(s.position[i]);
      if (Vec3d(s.normal[i]).dot(cam.toEye(p)) <= 0.0) continue;
      const auto apex = cam.project(p);
      if (!apex.inFront) continue;
      coneBase(p, Vec3d(s.normal[i]), cam.toEye(p), cone, base);
      outline.clear();
      for (const auto& b : base) {
        const auto q = cam.project(b);
        outline.push_back({float(q.x), float(q.y)});
      }
      // Neighbouring ids get unrelated colours, so each cone stands out as
      // it would in the ID buffer.
      const Colour c{0.15 + 0.8 * uniform01(1, stream, 3 * i), 0.15 + 0.8 * uniform01(1, stream, 3 * i + 1),
                     0.15 + 0.8 * uniform01(1, stream, 3 * i + 2), alpha_};
      out.fill(outline, c, float(apex.depth));
    }
  }

 private:
  double radius_ = 0, length_ = 0, alpha_ = 1;
  int triangles_ = 0;
};

}  // namespace

VF_REGISTER_VISUALISER(SplatCones, "SplatCones", "the hidden-surface filter's cones, one colour each (A.1.3, B.1.2)");

}  // namespace vf
