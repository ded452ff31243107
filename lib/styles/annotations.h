// Annotations a journal figure needs (issue 22 §4): a scale bar of a
// length in patient millimetres at the view's scale, a legend of the
// swarms, and text labels with leader lines to points of the anatomy. They
// are laid out on the page after composition, from the drawing itself (its
// layers' colours and kinds of marks, its bounding box) and the view, and
// go into Drawing::annotations, which the writers draw over the swarms in an
// "annotations" layer.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include "core/geometry.h"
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
  };
  std::vector<Label> labels;
  bool any() const { return scaleBar || legend || !labels.empty(); }
};

// The four corner names positions take, for messages.
const char* annotationPositions();
bool isAnnotationPosition(const std::string& p);

// Adds the annotations to `d` (its marks already composed, in page
// coordinates). `frame` is the volume the camera frames (patient mm to
// window). `hidden(window point)` says whether a labelled point is hidden
// from the eye; such a point gets its label but no leader. BadInput when
// the scale bar does not fit the printable box.
void annotate(Drawing& d, const AnnotationSettings& a, const View& view, const Volume& frame,
              const std::function<bool(const Vec3d&)>& hidden);

}  // namespace vf
