// One Jacobi step of Meyer et al.'s particle redistribution (thesis 4.2.1):
// the cotangent energy (eq. 4.1) between flies closer than σ, the repulsion
// velocity (4.3, 4.4), a move in the tangent plane (4.5) and a damped
// reprojection (4.6). Every fly's update reads only the previous positions,
// so the result is independent of thread count and of evaluation order.
// floatersStepReference is the plain C++ definition; floatersStepOpenCL
// (floaters_cl.cpp) runs kernels/redistribute.cl and must agree with it.
#pragma once
#include <vector>

#include "neighbours/cell_grid.h"
#include "volume/volume.h"

namespace vf {

class ComputeDevice;

struct FloaterSettings {
  double sigma = 0.0;        // radius of influence (window units)
  double rate = 0.5;         // gain on the diagonal Newton step: move = rate · v_t / Σ E''(r_ij)
  double maxStep = 0.0;      // longest move per step (window units)
  double stiffnessFloor = 0.5;  // pair distance (in σ) below which stiffness stops growing
  double iso = 0.5;          // normalised iso-value
  double damping = 0.5;      // reprojection scale (thesis: 1 oscillates)
  int reprojections = 1;     // reprojection iterations per step
  // Ignore neighbours whose normal faces away (n_i·n_j < 0): across a sheet
  // thinner than σ (a rib's cortex, a leaf) they are on the other surface.
  bool sameSideOnly = false;
};

struct FloaterStepResult {
  double energy = 0.0;       // Σ_{i<j} E_ij before the step (eq. 4.2)
  double meanMotion = 0.0;   // mean distance moved (window units)
};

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

FloaterStepResult floatersStepReference(const FloaterSettings& s, const Volume& vol, const CellGrid& grid,
                                        const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                                        std::vector<Vec3f>& newPos, std::vector<Vec3f>& newNormal, int threads);
FloaterStepResult floatersStepOpenCL(ComputeDevice& dev, const FloaterSettings& s, const Volume& vol,
                                     const CellGrid& grid, const std::vector<Vec3f>& pos,
                                     const std::vector<Vec3f>& normal, std::vector<Vec3f>& newPos,
                                     std::vector<Vec3f>& newNormal);

}  // namespace vf
