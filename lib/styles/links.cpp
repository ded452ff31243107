// Links (thesis 5.3.3, A.1.3 VLinks): draws the hatches LinkHatches made —
// each chain of flies, followed by its next pointers from its start — as
// polylines through the flies' positions, in the swarm's ink mixed towards
// the paper by the diffuse light (the thesis limits VLinks to diffuse
// lighting). A link is drawn only when the view shows both its flies (seen
// by the visibility stage for a filtering swarm, else facing the eye), so a
// hatch passing behind something or over the silhouette is cut there; each
// piece is one stroke, its colour from the mean light of its flies and its
// depth the mean of theirs.
#include <vector>

#include "core/error.h"
#include "styles/mark_size.h"
#include "styles/stipple_shading.h"
#include "styles/visualiser.h"
#include "volume/volume.h"

namespace vf {
namespace {

class Links : public Visualiser {
 public:
  Links(Params& p, const BuildContext& c) {
    width_ = MarkSize::read(p, "width", "0.25 pt", "line width: points, \"N mm\", \"N pt\" or \"N spacing\"");
    cull_ = p.getBool("cull_back_faces", true, "drop flies facing away from the eye (unfiltered swarms)");
    shade_ = p.getBool("shade", true, "mix the ink towards the paper by the diffuse light (false = plain ink)");
    (void)c;
  }

  std::vector<FieldNeed> needs() const override { return {{"link", "the Links visualiser"}}; }

  void draw(const SwarmInView& in, MarkList& out) const override {
    const Swarm& s = in.swarm;
    if (s.size() == 0) return;
    s.require("link", "the Links visualiser");
    if (s.link.values.size() != s.size()) return;
    const Camera& cam = in.view.camera;
    const float width = float(width_.points(in));
    const Colour paper = in.view.page.background.a > 0 ? in.view.page.background : Colour{1, 1, 1, 1};

    // Which flies this view shows, projected once.
    struct Shown { bool on; float x, y, depth; double light; };
    std::vector<Shown> shown(s.size(), Shown{false, 0, 0, 0, 0});
    for (size_t i = 0; i < s.size(); ++i) {
      const LinkPair& l = s.link[i];
      if (l[0] < 0 && l[1] < 0) continue;  // not in a hatch
      const Vec3d p(s.position[i]), n(s.normal[i]);
      if (in.filtered()) {
        if (!in.visible(i)) continue;
      } else if (cull_ && n.dot(cam.toEye(p)) <= 0.0) {
        continue;
      }
      const auto q = cam.project(p);
      if (!q.inFront) continue;
      shown[i] = Shown{true, float(q.x), float(q.y), float(q.depth), in.view.light.diffuse(n, p, cam)};
    }

    std::vector<PagePoint> line;
    double depth = 0.0, light = 0.0;
    auto flush = [&] {
      if (line.size() >= 2) {
        const double l = light / double(line.size());
        const Colour ink = shade_ ? inkTone(in.style.colour, paper, l) : in.style.colour;
        out.stroke(line, width, ink, float(depth / double(line.size())));
      }
      line.clear();
      depth = light = 0.0;
    };
    auto add = [&](size_t i) {
      line.push_back({shown[i].x, shown[i].y});
      depth += shown[i].depth;
      light += shown[i].light;
    };
    const int32_t n = int32_t(s.size());
    for (int32_t start = 0; start < n; ++start) {
      if (s.link[size_t(start)][0] >= 0 || s.link[size_t(start)][1] < 0) continue;  // not a hatch's start
      int32_t guard = n;  // a malformed (cyclic) chain cannot loop for ever
      for (int32_t a = start, b = s.link[size_t(a)][1]; b >= 0 && b < n && guard-- > 0;
           a = b, b = s.link[size_t(b)][1]) {
        if (shown[size_t(a)].on && shown[size_t(b)].on) {
          if (line.empty()) add(size_t(a));
          add(size_t(b));
        } else {
          flush();
        }
      }
      flush();
    }
  }

 private:
  MarkSize width_;
  bool cull_ = true, shade_ = true;
};

}  // namespace

VF_REGISTER_VISUALISER(Links, "Links",
                       "draws the hatches of LinkHatches as polylines, diffuse-lit, cut where hidden (5.3.3)");

}  // namespace vf
