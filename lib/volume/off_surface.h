// Flies that are not on their iso-surface. |F − iso| / |∇F| (stats'
// surface error) is a first-order figure that cannot tell a fly stranded on
// a flat plateau (∇F = 0: infinite) from one on a shallow slope; this looks
// for the surface itself: a fly is off it when F − iso keeps one sign all
// along its normal line within ±`voxels`, so no surface passes that close,
// and it is not within a hundredth of a voxel of it to first order.
// stats can report the count (e.g. as `off_surface`).
#pragma once
#include <cstddef>

#include "swarm/swarm.h"
#include "volume/volume.h"

namespace vf {

size_t countOffSurface(const Swarm& s, const Volume& vol, double isoNormalised, double voxels = 1.0, int threads = 0);

}  // namespace vf
