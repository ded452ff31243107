// Backend-free drawing primitives: what visualisers produce and writers
// consume. Units are page points (1/72 inch), y down. Layers keep each
// swarm's primitives together in draw order.
#pragma once
#include <array>
#include <string>
#include <vector>

#include "drawing/colour.h"

namespace vf {

struct Dot {
  float x, y, radius;
  Colour colour;
};

struct Stroke {
  std::vector<std::array<float, 2>> points;
  float width;
  Colour colour;
};

// A filled closed polygon (the SplatCones inspection view).
struct Fill {
  std::vector<std::array<float, 2>> points;
  Colour colour;
};

// Within a layer, fills are painted first, then dots, then strokes.
struct Layer {
  std::string name;
  std::vector<Fill> fills;
  std::vector<Dot> dots;
  std::vector<Stroke> strokes;
};

struct Drawing {
  double width = 425.2, height = 425.2;  // points (150 mm)
  Colour background{1, 1, 1, 1};
  std::vector<Layer> layers;
  size_t dotCount() const;
};

}  // namespace vf
