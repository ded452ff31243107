#include "preview/step_snapshots.h"

#include <algorithm>

namespace vf {

uint64_t StepSnapshots::bytesOf(const Swarm& s) {
  uint64_t b = s.position.size() * sizeof(Vec3f) + s.normal.size() * sizeof(Vec3f) + s.random.size() * sizeof(float);
  s.forEachField([&](const char*, const char*, const auto& f) {
    b += f.values.size() * sizeof(typename std::decay_t<decltype(f.values)>::value_type);
  });
  return b;
}

size_t StepSnapshots::latestKept(size_t i, size_t upTo) const {
  if (i >= steps_.size()) return 0;
  for (size_t k = std::min(upTo, steps_[i].size()); k > 0; --k)
    if (steps_[i][k - 1]) return k;
  return 0;
}

void StepSnapshots::keepPrefix(const StepSnapshots& o, size_t i, size_t steps) {
  auto& mine = steps_.at(i);
  mine.assign(o.steps_.at(i).begin(), o.steps_.at(i).begin() + long(steps));
  for (const auto& s : mine)
    if (s) bytes_ += bytesOf(*s);
  trim();
}

void StepSnapshots::push(size_t i, const Swarm& s) {
  steps_.at(i).emplace_back(s);
  bytes_ += bytesOf(s);
  trim();
}

void StepSnapshots::trim() {
  auto drop = [&](std::optional<Swarm>& s) {
    if (!s) return;
    bytes_ -= bytesOf(*s);
    s.reset();
  };
  // Intermediate steps, earliest first across the swarms...
  size_t longest = 0;
  for (const auto& v : steps_) longest = std::max(longest, v.size());
  for (size_t k = 0; k + 1 < longest && bytes_ > budget_; ++k)
    for (auto& v : steps_)
      if (k + 1 < v.size() && bytes_ > budget_) drop(v[k]);
  // ...then the last steps, swarm by swarm.
  for (auto& v : steps_)
    if (!v.empty() && bytes_ > budget_) drop(v.back());
}

}  // namespace vf
