// How well cone splatting agrees with the ray-cast truth for one swarm in one
// view: both judge the same candidates (the front-facing flies on the page),
// splatting's "visible" is label 1, the truth's is an unoccluded ray.
// precision = both / splat-visible, recall = both / truth-visible.
#pragma once
#include <cstddef>
#include <cstdint>
#include <vector>

#include "view/cone_splat.h"

namespace vf {

struct Agreement {
  size_t frontFacing = 0, visibleSplat = 0, visibleTruth = 0, both = 0;
  double precision() const { return visibleSplat ? double(both) / double(visibleSplat) : 1.0; }
  double recall() const { return visibleTruth ? double(both) / double(visibleTruth) : 1.0; }
  double f1() const {
    const double p = precision(), r = recall();
    return p + r > 0 ? 2 * p * r / (p + r) : 0.0;
  }
};

// The flies the truth is asked about: every label but kNotDrawn.
std::vector<uint8_t> truthCandidates(const std::vector<uint8_t>& labels);
Agreement compareVisibility(const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth);

}  // namespace vf
