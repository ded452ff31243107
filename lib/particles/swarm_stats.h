// Statistics of a swarm that several stages read: how far apart its flies
// sit (the spacing the visibility cones, link hatching and the quality
// report are sized by) and which flies have left their iso-surface.
//
// countOffSurface: |F − iso| / |∇F| (stats'
// surface error) is a first-order figure that cannot tell a fly stranded on
// a flat plateau (∇F = 0: infinite) from one on a shallow slope; this looks
// for the surface itself: a fly is off it when F − iso keeps one sign all
// along its normal line within ±`voxels`, so no surface passes that close,
// and it is not within a hundredth of a voxel of it to first order.
// stats can report the count (e.g. as `off_surface`).
#pragma once
#include <cstddef>

#include "particles/swarm.h"
#include "volume/volume.h"

namespace vf {

// Median nearest-neighbour distance of the flies, in window units, from an
// evenly strided sample (deterministic); 0 for fewer than two flies.
double particleSpacing(const Swarm& swarm, int threads = 1);

size_t countOffSurface(const Swarm& s, const Volume& vol, double isoNormalised, double voxels = 1.0, int threads = 0);

}  // namespace vf
