// The last word of population control on clumps (issue 12): one fly of every
// pair closer than a distance is removed, closest pair first, so no two flies
// that stay are closer than it. Redistribution steps remake close pairs where
// the surface is narrower than a few spacings (twigs, leaf edges, the two
// sides of sheets thinner than the spacing: repulsion there pushes flies
// along and across rather than apart), so this runs where no step follows.
#pragma once
#include <cstddef>
#include <vector>

#include "particles/swarm.h"

namespace vf {

// Removes one fly of each pair (i, j) with |p_i − p_j| < factor·min(h_i, h_j),
// h_i = flySpacing[i] when given, else h. Pairs are taken in order of
// distance (ties by index), and of the two the fly with more neighbours
// within its h goes (ties: the higher index), so the result is a function
// of the positions alone: the same for any thread count. Returns the number
// removed. Links are dropped, as by Swarm::compact.
size_t thinClosePairs(Swarm& swarm, double factor, double h, int threads,
                      const std::vector<float>* flySpacing = nullptr);

}  // namespace vf
