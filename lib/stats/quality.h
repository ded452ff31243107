// Quality figures for a swarm (thesis figure 4.3's claim made measurable):
// distance to the surface |F(p)|/|∇F(p)| in voxels, and the nearest-neighbour
// distance's mean and coefficient of variation (std/mean) as the uniformity
// figure — 0 for a perfect hexagonal packing, about 0.5 for random points.
#pragma once
#include <cstddef>

#include "swarm/swarm.h"
#include "volume/volume.h"

namespace vf {

struct SwarmQuality {
  size_t particles = 0;
  double surfaceErrorMean = 0, surfaceErrorMax = 0;  // voxels
  // The max is a first-order estimate that explodes where ∇F nearly
  // vanishes; the 99th percentile is the robust figure.
  double surfaceErrorP99 = 0;
  double nnMean = 0, nnCv = 0;                       // window units, ratio
  size_t isolated = 0;  // flies with no neighbour within the search radius
  size_t outside = 0;   // flies outside the data's window box
};

// `iso` normalised. `searchRadius` bounds the nearest-neighbour search
// (window units; 0 = 4·Δx of the locating step, else 8 voxels).
SwarmQuality measureSwarm(const Swarm& s, const Volume& vol, double iso, int threads, double searchRadius = 0);

}  // namespace vf
