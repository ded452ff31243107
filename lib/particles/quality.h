// Quality figures for a swarm (thesis figure 4.3's claim made measurable):
// distance to the surface |F(p)|/|∇F(p)| in voxels, the nearest-neighbour
// distance's mean and coefficient of variation (std/mean) as the uniformity
// figure — 0 for a perfect hexagonal packing, about 0.5 for random points —
// the clumps and holes a reader of a stipple sees, and how much of the
// sampling lattice of a brute-force start is left.
#pragma once
#include <cstddef>

#include "particles/swarm.h"
#include "volume/volume.h"

namespace vf {

struct SwarmQuality {
  size_t particles = 0;
  double surfaceErrorMean = 0, surfaceErrorMax = 0;  // voxels
  // The max is a first-order estimate that explodes where ∇F nearly
  // vanishes; the 99th percentile is the robust figure.
  double surfaceErrorP99 = 0;
  double nnMean = 0, nnCv = 0;                       // window units, ratio
  double nnMedian = 0;                               // window units
  // Fractions of the measured flies whose nearest neighbour is closer than
  // 0.5× (clumps) or farther than 1.5× (holes) the median distance.
  double nnClumps = 0, nnHoles = 0;
  // Grid alignment of neighbour directions: the share of each fly's
  // (up to kLatticeNeighbours) nearest-neighbour directions, in its tangent
  // plane, within kLatticeDegrees of a window axis projected into that plane,
  // divided by the share uniformly random directions would have there.
  // 1 = no lattice left; a brute-force start on a face along the grid ≈ 9.
  double lattice = 0;
  // Angle between neighbouring flies' normals, degrees: over every fly and
  // each of its (up to kLatticeNeighbours) nearest neighbours within the
  // search radius, the median and the 90th percentile. A smooth surface
  // sampled finely gives small angles; a slice staircase or voxel terraces
  // show as a long tail (docs/scan-smoothing.md). 0 without normals.
  double normalAngleMedianDeg = 0, normalAngleP90Deg = 0;
  size_t isolated = 0;  // flies with no neighbour within the search radius
  size_t outside = 0;   // flies outside the data's window box
};

constexpr int kLatticeNeighbours = 4;
constexpr double kLatticeDegrees = 5.0;

// `iso` normalised. `searchRadius` bounds the nearest-neighbour search
// (window units; 0 = 4·Δx of the locating step, else 8 voxels).
SwarmQuality measureSwarm(const Swarm& s, const Volume& vol, double iso, int threads, double searchRadius = 0);

// The same nearest-neighbour figures (nn_mean, nn_cv, median, clumps, holes,
// lattice, normal angles, isolated) for bare points with normals, e.g. another tool's
// particles; normals may be empty (then the lattice and
// normal-angle figures are 0).
SwarmQuality measurePoints(const std::vector<Vec3f>& position, const std::vector<Vec3f>& normal, double searchRadius,
                           int threads);

}  // namespace vf
