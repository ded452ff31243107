// Draws a traced hatch (styles/hatch_tracer.h) as the polylines of its
// segments whose linked fly the view shows: a hatch passing behind
// something, or over the silhouette, is cut there (thesis 5.3). Each piece's
// depth is the mean of its points', for composition; `seed` is the fly it
// was traced from.
#pragma once
#include "styles/drawing.h"
#include "styles/hatch_tracer.h"
#include "view/camera.h"

namespace vf {

template <class Shown>
void drawShownSegments(const HatchTracer::Hatch& hatch, const Camera& cam, Shown&& shown, float width,
                       const Colour& colour, MarkList& out, std::vector<PagePoint>& line, uint32_t seed = kNoFly) {
  line.clear();
  double depth = 0;
  for (size_t seg = 0; seg <= hatch.segmentFly.size(); ++seg) {
    if (seg < hatch.segmentFly.size() && shown(hatch.segmentFly[seg])) {
      if (line.empty()) {
        const auto q = cam.project(hatch.points[seg]);
        line.push_back({float(q.x), float(q.y)});
        depth = q.depth;
      }
      const auto q = cam.project(hatch.points[seg + 1]);
      line.push_back({float(q.x), float(q.y)});
      depth += q.depth;
      continue;
    }
    if (line.size() >= 2) out.stroke(line, width, colour, float(depth / double(line.size())), seed);
    line.clear();
  }
}

}  // namespace vf
