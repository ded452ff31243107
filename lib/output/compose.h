// Composition of swarms into one drawing (thesis B.1 "Depth test", B.2.2
// step 11). The rule, in full:
//
//  1. Swarms are taken in draw order (`order`, ties by position in the scene).
//  2. The marks of every swarm with depth test on form one block, painted far
//     to near by each mark's depth, so a nearer mark of any depth-tested
//     swarm covers a farther one of any other; equal depths keep draw order,
//     then the order the visualiser wrote them. The block is painted at the
//     place of the first depth-tested swarm in draw order.
//     Marks that do not overlap on the page are then regrouped so each swarm's
//     marks form as few unbroken runs as possible (a run is one layer in SVG
//     and one group in PDF): only overlapping marks need the depth order,
//     and they keep it, so the picture is exactly the strict depth order's
//     (marks count as overlapping within a PNG pixel of each other, where
//     antialiasing blends them).
//  3. A swarm with depth test off is painted whole, in the order its
//     visualiser wrote its marks, at its own place in draw order: under the
//     block when it comes before the first depth-tested swarm, over it
//     otherwise. This is how contours stay uninterrupted by the stipples
//     around them.
//
// That is `interleave` on. Off (the default: what the thesis does, swarms
// drawn in order with the depth test deciding what shows), rule 2 sorts each
// depth-tested swarm by depth on its own and paints the swarms one after
// another in draw order: one unbroken layer per swarm, which is what a user
// recolouring a swarm in Inkscape needs; where marks of two swarms overlap
// on the page the later swarm's are on top whatever their depths (hidden
// flies are already gone: the visibility stage decided what shows).
#pragma once
#include <string>
#include <vector>

#include "styles/drawing.h"

namespace vf {

struct SwarmMarks {
  std::string name;
  int order = 0;
  bool depthTest = true;
  MarkList marks;
};

struct Composition {
  double width = 425.2, height = 425.2;  // page, points
  PageBox clip{0, 0, 425.2, 425.2};
  Colour background{1, 1, 1, 1};
  bool interleave = false;
  // Overlap is judged with every mark grown by this much (points): one pixel
  // of the PNG, where antialiasing spreads a mark into its neighbours.
  double pixel = 72.0 / 200.0;
};

// `swarms` in scene order; each becomes a layer of the drawing in that order.
// Their marks are in the printable box's coordinates (the camera's page) and
// come out moved to the page's, by the box's corner.
Drawing compose(const std::vector<SwarmMarks>& swarms, const Composition& c);

}  // namespace vf
