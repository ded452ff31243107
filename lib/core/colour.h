// An ink or page colour, straight (not premultiplied) RGBA in 0..1.
#pragma once
#include <string>

namespace vf {

struct Colour {
  double r = 0, g = 0, b = 0, a = 1;
  // "#rrggbb", "#rrggbbaa" or a few names (black, white, red, ...).
  static bool parse(const std::string& text, Colour& out);
  // The names parse() knows, "black, white, ...", for messages.
  static std::string names();
};

}  // namespace vf
