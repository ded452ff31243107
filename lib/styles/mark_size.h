// Sizes of marks on the page. A size is a number of points, or a string with
// its unit: "0.2 mm", "0.6 pt", or "0.4 spacing" — a multiple of the swarm's
// particle spacing σ′ as it appears on the page. All three are physical: the
// same scene prints the same at any PNG resolution.
#pragma once
#include <string>

#include "core/params.h"

namespace vf {

struct SwarmInView;

struct MarkSize {
  double value = 0.0;
  bool inSpacings = false;  // else points
  double points(const SwarmInView& in) const;
  std::string text() const;
  // Parses `key` of p; fails naming the key on a bad value or one not > 0.
  static MarkSize read(Params& p, const std::string& key, const std::string& def, const std::string& help);
  // "0.4 spacing" -> {0.4, true}; false if text is not a size.
  static bool parse(const std::string& text, MarkSize& out);
};

}  // namespace vf
