// How the two SVG writers (svg_writer.cpp, plot_writer.cpp) spell numbers
// and colours, so the picture and the plotter file agree to the digit.
#pragma once
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>

#include "core/colour.h"

namespace vf {

// Shortest fixed-point text with at most `decimals` decimals: 0.001 pt is
// 0.35 µm on paper (0.001 mm in a plotter file), far below any printer's
// dot or pen's line.
inline std::string svgNumber(double v, int decimals = 3) {
  char buf[64];
  if (std::abs(v) < 0.5 * std::pow(10.0, -decimals)) v = 0.0;
  auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::fixed, decimals);
  char* end = r.ptr;
  if (decimals > 0) {
    while (end[-1] == '0') --end;
    if (end[-1] == '.') --end;
  }
  return std::string(buf, end);
}

// "#rrggbb" (alpha goes in a separate opacity attribute).
inline std::string svgColour(const Colour& c) {
  auto byte = [](double v) { return int(std::lround(std::clamp(v, 0.0, 1.0) * 255.0)); };
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", byte(c.r), byte(c.g), byte(c.b));
  return buf;
}

}  // namespace vf
