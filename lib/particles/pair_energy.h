// The pair physics shared by redistribution (floaters) and link hatching:
// Meyer et al.'s cotangent energy between two flies closer than σ (thesis
// eq. 4.1) with its derivatives (4.4), the separation of a pair, with a
// deterministic direction for coincident flies, and the repulsion sum of the
// diagonal Newton step both take.
#pragma once
#include <cstdint>
#include <vector>

#include "core/geometry.h"
#include "particles/cell_grid.h"

namespace vf {

// The unit direction from fly j (at q) to fly i (at p) and their distance,
// when j lies within sigma and is not i. Coincident flies (closer than
// `tiny`) get a direction from a hash of the pair, opposite for i and j, so
// they separate the same way whatever the thread count.
bool pairSeparation(uint32_t i, uint32_t j, const Vec3d& p, const Vec3d& q, double sigma2, double tiny, Vec3d& r,
                    double& d);
// Cotangent energy and its derivative (eqs. 4.1, 4.4) for r in (0, σ].
double cotEnergy(double r, double sigma);
double cotEnergyDerivative(double r, double sigma);
double cotEnergySecondDerivative(double r, double sigma);

// The stiffness of a pair is taken no closer than `fraction`·σ: near-
// coincident flies (where the surface grazes a lattice point) would
// otherwise part by only half their tiny distance per step.
struct StiffnessFloor {
  double distance, stiffness;
  StiffnessFloor(double fraction, double sigma)
      : distance(fraction * sigma), stiffness(cotEnergySecondDerivative(distance, sigma)) {}
};

// E'(r) and E''(r) of one pair, from whichever evaluation of eq. 4.1 the
// caller uses (the floaters share one sin/cos with their OpenCL kernel).
struct PairSlope {
  double first, second;
};

// The two sums of a diagonal Newton step for one fly: the repulsion
// Σ −E'(r) r̂ and the floored stiffness Σ E''(r).
struct PairRepulsion {
  Vec3d v{0.0};
  double stiffness = 0.0;
};

// The repulsion on fly i from the flies within sigma of it, in the grid's
// visiting order (so sums are the same for any thread count). With
// sameSideOnly, neighbours whose normal faces away (n_i·n_j < 0) are skipped:
// across a sheet thinner than σ they lie on the other surface. `slope(d)`
// gives the pair's PairSlope at distance d.
template <class Slope>
PairRepulsion pairRepulsion(const CellGrid& grid, const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                            size_t i, double sigma, bool sameSideOnly, const StiffnessFloor& floor, Slope&& slope) {
  // Closer than tiny the direction is undefined, and pairSeparation picks one.
  const double sigma2 = sigma * sigma, tiny = 1e-6 * sigma;
  const Vec3d p(pos[i]);
  PairRepulsion out;
  grid.forEachNear(pos[i], [&](uint32_t j, const Vec3f& qf) {
    if (j == i) return;
    if (sameSideOnly && normal[i].dot(normal[j]) < 0.0f) return;
    Vec3d r;
    double d;
    if (!pairSeparation(uint32_t(i), j, p, Vec3d(qf), sigma2, tiny, r, d)) return;
    const PairSlope e = slope(d);
    out.v -= r * e.first;
    out.stiffness += d < floor.distance ? floor.stiffness : e.second;
  });
  return out;
}

}  // namespace vf
