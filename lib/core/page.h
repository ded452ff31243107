// The page a figure is drawn on, and rectangles on it, in points (1/72
// inch), y down: shared by the views that frame the data on the page and the
// drawings and writers that fill it.
#pragma once
#include <algorithm>

#include "core/colour.h"

namespace vf {

// A rectangle on the page, points.
struct PageBox {
  double x = 0, y = 0, width = 0, height = 0;
};

// The page the view is drawn on, in points (1/72 inch). The camera frames
// the data in the printable box inside the margins; per-view raster stages
// tie their defaults to the PNG resolution.
struct Page {
  double width = 425.2, height = 425.2;
  double margin = 0.0;  // on every side
  double dpi = 200.0;
  Colour background{1, 1, 1, 1};  // alpha 0: transparent
  // The print floor (points): no dot is drawn smaller across, no line
  // thinner (docs/drawing.md, "The print floor").
  double minDot = 0.0, minLine = 0.0;
  PageBox printable() const { return {margin, margin, width - 2 * margin, height - 2 * margin}; }
  double pixelsAcross() const { return std::max(width, height) * dpi / 72.0 - 2 * margin * dpi / 72.0; }
};

}  // namespace vf
