// Contours as long strokes (issue 21 §2): traced pieces overlap — each is
// centred on its own fly, and the flies along one silhouette are a spacing
// apart — so drawn as they come they are many short, parallel, overlapping
// strokes. Here, in page space and in the pieces' priority order, each
// piece keeps only its points farther than `cover` from the strokes already
// kept, and one point into the cover at each end of what it keeps (one
// piece where several run side by side, ending a step from the next), and then the kept pieces
// are chained end to end where their ends lie within `join` and their
// directions agree within `maxTurnDeg`, as Freestyle chains its view edges.
#pragma once
#include <vector>

#include "styles/drawing.h"

namespace vf {

struct PagePolyline {
  std::vector<PagePoint> points;
  float depth = 0;
};

std::vector<PagePolyline> chainStrokes(const std::vector<PagePolyline>& pieces, double cover, double join,
                                       double maxTurnDeg = 45.0);

}  // namespace vf
