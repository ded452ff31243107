// Annotations a journal figure needs (issue 22 §4): a scale bar of a
// length in patient millimetres at the view's scale, a legend of the
// swarms, and text labels with leader lines to points of the anatomy. They
// are laid out on the page after composition, from the drawing itself (its
// layers' colours and kinds of marks, its bounding box) and the view, and
// go into Drawing::annotations, which the writers draw over the swarms in an
// "annotations" layer.
#pragma once
#include <array>
#include <functional>
#include <string>
#include <vector>

#include "core/geometry.h"
#include "particles/swarm.h"
#include "styles/drawing.h"
#include "view/view.h"
#include "volume/volume.h"

namespace vf {

struct AnnotationSettings {
  // [annotations] scale_bar = { length_mm, position }
  bool scaleBar = false;
  double barLengthMm = 10.0;
  std::string barPosition = "bottom-left";  // bottom-left, bottom-right, top-left, top-right
  std::string barLocation = "[annotations]";  // "file:line", for messages
  // legend = true; legend_position
  bool legend = false;
  std::string legendPosition = "top-right";
  double fontPt = 8.0;
  struct Label {
    std::string text;
    Vec3d at{0.0};         // patient mm (LPS)
    std::string location;  // "file:line", for messages
    std::string on;        // the swarm whose visible flies the anchor snaps to; "" = any
    double snapMm = 15.0;  // how far from `at` (patient mm) the anchor may snap
    bool leader = true;    // false: no leader (and drawn even when no anchor is found)
    bool hasPosition = false;
    std::array<double, 2> position{0.0, 0.0};  // by hand: the text's left baseline end, page mm from its top-left
  };
  std::vector<Label> labels;
  bool any() const { return scaleBar || legend || !labels.empty(); }
};

// The four corner names positions take, for messages.
const char* annotationPositions();
bool isAnnotationPosition(const std::string& p);

// What labels' anchors snap to (issue 33 §2): each swarm's flies seen in
// this view (window coordinates): seen by the visibility stage for a
// filtering swarm, facing the eye for another.
struct LabelAnchors {
  struct Swarm {
    std::string name;
    std::vector<Vec3d> visible;
  };
  std::vector<Swarm> swarms;
  // One line per label whose anchor cannot be placed.
  std::function<void(const std::string&)> warn;
};

// Adds the annotations to `d` (its marks already composed, in page
// coordinates). `frame` is the volume the camera frames (patient mm to
// window). A label's anchor is the visible fly (of swarm `on`, or of any)
// nearest its `at` within snap_mm; without one the label is reported
// through `anchors.warn` and drawn (with no leader) only if leader = false.
// Labels go in columns beside the drawing. BadInput
// when the scale bar does not fit the printable box, or `on` names no swarm.
void annotate(Drawing& d, const AnnotationSettings& a, const View& view, const Volume& frame,
              const LabelAnchors& anchors);

// [camera] frame = "drawing": shrinks and moves the fitted view so the
// labels' columns fit beside the drawing inside the printable box (their
// sides judged from the projected `at` points against the flies' middle).
// No labels placed by the layout: unchanged.
void reserveLabelRoom(View& view, const AnnotationSettings& a, const Volume& frame,
                      const std::vector<const Swarm*>& swarms);

// The page box a label's text takes (estimated as the layout does):
// x0, y0, x1, y1 in page points.
std::array<double, 4> annotationTextBox(const TextMark& t);

}  // namespace vf
