#include "particles/floaters.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"
#include "particles/pair_energy.h"
#include "particles/surface_moves.h"
#include "particles/surface_step.h"

namespace vf {

void FloaterAdaptive::reset(size_t flies, float gain0) {
  gain.assign(flies, gain0);
  energy.assign(flies, std::numeric_limits<float>::infinity());
}

namespace {
// sin and cos on [0, π/2] by their Taylor series (error below 6e-8 there);
// the pair angle never leaves that range. Twin of vf_sin_cos_quarter in
// kernels/redistribute.cl, so both paths use one formula.
inline double sinCosQuarter(double x, double& c) {
  const double x2 = x * x;
  c = 1.0 + x2 * (-0.5 + x2 * (1.0 / 24.0 + x2 * (-1.0 / 720.0 + x2 * (1.0 / 40320.0 +
      x2 * (-1.0 / 3628800.0 + x2 * (1.0 / 479001600.0))))));
  return x * (1.0 + x2 * (-1.0 / 6.0 + x2 * (1.0 / 120.0 + x2 * (-1.0 / 5040.0 + x2 * (1.0 / 362880.0 +
         x2 * (-1.0 / 39916800.0 + x2 * (1.0 / 6227020800.0)))))));
}
}  // namespace

FloaterStepResult floatersStepReference(const FloaterSettings& s, const Volume& vol, const CellGrid& grid,
                                        const std::vector<Vec3f>& pos, const std::vector<Vec3f>& normal,
                                        std::vector<Vec3f>& newPos, std::vector<Vec3f>& newNormal, int threads,
                                        FloaterAdaptive* adaptive) {
  const size_t n = pos.size();
  newPos.resize(n);
  newNormal.resize(n);
  const StiffnessFloor floor(s.stiffnessFloor, s.sigma);
  const double k = M_PI_2 / s.sigma;
  // A fixed chunk count keeps the sums identical for any thread count.
  const size_t chunks = 64;
  std::vector<double> energy(chunks, 0.0), motion(chunks, 0.0);
  parallelChunks(n, threads, chunks, [&](size_t c, size_t b, size_t e) {
    double ec = 0.0, mc = 0.0;
    for (size_t i = b; i < e; ++i) {
      const Vec3d p(pos[i]);
      double ei = 0.0;
      const PairRepulsion rep = pairRepulsion(grid, pos, normal, i, s.sigma, s.sameSideOnly, floor, [&](double d) {
        // Eqs. 4.1 and 4.4 and the second derivative, sharing one sin/cos.
        double cs;
        const double a = d * k, sn = sinCosQuarter(a, cs);
        ei += cs / sn + a - M_PI_2;
        return PairSlope{k * (1.0 - 1.0 / (sn * sn)), k * k * 2.0 * cs / (sn * sn * sn)};
      });
      const Vec3d g = stepGradient(vol, p, Vec3d(normal[i]));
      // A diagonal Newton step: the repulsion divided by the summed
      // stiffness of the pairs, so close pairs part by a fraction of their
      // distance instead of overshooting into their other neighbours.
      double rate = s.rate;
      if (adaptive) {
        // Float like the kernel, so both paths take the same decisions.
        const float e = float(ei);
        rate = adaptive->gain[i] = adaptGain(*adaptive, adaptive->gain[i], adaptive->energy[i], e);
        adaptive->energy[i] = e;
      }
      const Vec3d move = rep.stiffness > 0.0 ? tangentPart(rep.v, g) * (rate / rep.stiffness) : Vec3d(0.0);
      mc += moveOnSurface(vol, s, p, g, move, newPos[i], newNormal[i]);
      ec += ei;
    }
    energy[c] = ec;
    motion[c] = mc;
  });
  FloaterStepResult r;
  for (size_t c = 0; c < chunks; ++c) { r.energy += energy[c]; r.meanMotion += motion[c]; }
  r.energy *= 0.5;  // each pair was counted from both ends
  r.meanMotion = n ? r.meanMotion / double(n) : 0.0;
  return r;
}

FloaterStepResult FloaterRun::step(Swarm& swarm, const Volume& vol, ComputeDevice* dev, int threads) {
  FloaterAdaptive* a = nullptr;
  if (adaptive) {
    if (state.gain.size() != swarm.size()) state.reset(swarm.size(), float(settings.rate));
    a = &state;
  }
  grid.build(swarm.position, float(settings.sigma), threads);
  FloaterStepResult r = dev ? floatersStepOpenCL(*dev, settings, vol, grid, swarm.position, swarm.normal, next, nextNormal, a)
                            : floatersStepReference(settings, vol, grid, swarm.position, swarm.normal, next, nextNormal,
                                                    threads, a);
  swarm.position.swap(next);
  swarm.normal.swap(nextNormal);
  if (!adaptive) settings.rate *= rateDecay;
  return r;
}

}  // namespace vf
