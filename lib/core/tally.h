// Counts of values, remembering the order each was first seen: the
// commonest value, the first seen of those on a tie. What the writers use
// to pick the colour and width a layer or a pen sets once.
#pragma once
#include <cstddef>
#include <map>
#include <utility>

namespace vf {

template <class Key>
class Tally {
 public:
  void add(const Key& k) { ++counts_.try_emplace(k, 0, seen_++).first->second.first; }
  bool empty() const { return counts_.empty(); }
  // Undefined when empty.
  const Key& commonest() const {
    auto best = counts_.begin();
    for (auto it = counts_.begin(); it != counts_.end(); ++it)
      if (it->second.first > best->second.first ||
          (it->second.first == best->second.first && it->second.second < best->second.second))
        best = it;
    return best->first;
  }

 private:
  std::map<Key, std::pair<size_t, size_t>> counts_;  // count, first seen
  size_t seen_ = 0;
};

}  // namespace vf
