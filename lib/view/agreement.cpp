#include "view/agreement.h"

namespace vf {

std::vector<uint8_t> truthCandidates(const std::vector<uint8_t>& labels) {
  std::vector<uint8_t> c(labels.size());
  for (size_t i = 0; i < labels.size(); ++i) c[i] = labels[i] != kNotDrawn;
  return c;
}

Agreement compareVisibility(const std::vector<uint8_t>& labels, const std::vector<uint8_t>& truth) {
  Agreement a;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] == kNotDrawn) continue;
    ++a.frontFacing;
    const bool s = labels[i] == 1, t = truth[i] != 0;
    a.visibleSplat += s;
    a.visibleTruth += t;
    a.both += s && t;
  }
  return a;
}

}  // namespace vf
