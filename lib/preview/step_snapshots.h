// The preview's kept flies: each swarm's flies after each script step, so a
// change to step K re-runs the script from K on the flies of step K-1. They
// are kept within a byte budget (a quarter of --max-memory by default):
// when over it, the oldest intermediate steps go first and every swarm's
// last step last, since that one spares re-running an unchanged swarm. A
// step not kept only means re-running from an earlier one.
#pragma once
#include <cstdint>
#include <optional>
#include <vector>

#include "particles/swarm.h"

namespace vf {

class StepSnapshots {
 public:
  explicit StepSnapshots(size_t swarms = 0, uint64_t budget = UINT64_MAX) : steps_(swarms), budget_(budget) {}

  size_t swarms() const { return steps_.size(); }
  // The latest step <= upTo (1-based: the flies after that step) whose
  // flies are kept for swarm i; 0 for none.
  size_t latestKept(size_t i, size_t upTo) const;
  // Swarm i's flies after `step` (latestKept gave it).
  const Swarm& after(size_t i, size_t step) const { return *steps_.at(i).at(step - 1); }
  // Takes swarm i's first `steps` entries from `o`, for a run resumed there.
  void keepPrefix(const StepSnapshots& o, size_t i, size_t steps);
  // Swarm i's flies after its next step; frees kept steps while over budget.
  void push(size_t i, const Swarm& s);
  uint64_t bytes() const { return bytes_; }

  // What a swarm's flies occupy: positions, normals, values and every field.
  static uint64_t bytesOf(const Swarm& s);

 private:
  void trim();
  std::vector<std::vector<std::optional<Swarm>>> steps_;
  uint64_t bytes_ = 0, budget_;
};

}  // namespace vf
