#include "redistribution/floaters.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/parallel.h"
#include "core/random.h"
#include "redistribution/surface.h"

namespace vf {

bool pairSeparation(uint32_t i, uint32_t j, const Vec3d& p, const Vec3d& q, double sigma2, double tiny, Vec3d& r,
                    double& d) {
  r = p - q;
  const double d2 = r.lengthSqr();
  if (d2 >= sigma2) return false;
  if (d2 < tiny * tiny) {
    const uint64_t h = randomBits(0, std::min<uint64_t>(i, j), std::max<uint64_t>(i, j));
    r = Vec3d(double(h & 0xffff) - 32767.5, double((h >> 16) & 0xffff) - 32767.5, double((h >> 32) & 0xffff) - 32767.5);
    r *= (i < j ? 1.0 : -1.0) / r.length();
    d = tiny;
  } else {
    d = std::sqrt(d2);
    r /= d;
  }
  return true;
}

double cotEnergy(double r, double sigma) {
  const double a = r / sigma * M_PI_2;
  return 1.0 / std::tan(a) + a - M_PI_2;
}

double cotEnergySecondDerivative(double r, double sigma) {
  const double a = r / sigma * M_PI_2, s = std::sin(a), k = M_PI_2 / sigma;
  return k * k * 2.0 * std::cos(a) / (s * s * s);
}

double cotEnergyDerivative(double r, double sigma) {
  const double s = std::sin(r / sigma * M_PI_2);
  return M_PI_2 / sigma * (1.0 - 1.0 / (s * s));
}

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
  // Flies closer than this are treated as coincident: their direction is
  // undefined, so they part along a fixed pseudo-random axis instead.
  const double tiny = 1e-6 * s.sigma;
  const double floorDistance = s.stiffnessFloor * s.sigma;
  const double floorStiffness = cotEnergySecondDerivative(floorDistance, s.sigma);
  const double k = M_PI_2 / s.sigma, sigma2 = s.sigma * s.sigma;
  // A fixed chunk count keeps the sums identical for any thread count.
  const size_t chunks = 64;
  std::vector<double> energy(chunks, 0.0), motion(chunks, 0.0);
  parallelChunks(n, threads, chunks, [&](size_t c, size_t b, size_t e) {
    double ec = 0.0, mc = 0.0;
    for (size_t i = b; i < e; ++i) {
      const Vec3d p(pos[i]);
      Vec3d v(0.0);
      double ei = 0.0, stiffness = 0.0;
      grid.forEachNear(pos[i], [&](uint32_t j, const Vec3f& qf) {
        if (j == i) return;
        if (s.sameSideOnly && normal[i].dot(normal[j]) < 0.0f) return;
        Vec3d r;
        double d;
        if (!pairSeparation(uint32_t(i), j, p, Vec3d(qf), sigma2, tiny, r, d)) return;
        // Eqs. 4.1 and 4.4 and the second derivative, sharing one sin/cos.
        double cs;
        const double a = d * k, sn = sinCosQuarter(a, cs);
        ei += cs / sn + a - M_PI_2;
        v -= r * (k * (1.0 - 1.0 / (sn * sn)));
        stiffness += d < floorDistance ? floorStiffness : k * k * 2.0 * cs / (sn * sn * sn);
      });
      // The fly's normal is the gradient direction from its last step, so
      // the tangent plane needs no new samples.
      const Vec3d ni(normal[i]);
      const Vec3d g = ni.lengthSqr() > 0.0 ? -ni : vol.gradient(p);
      // A diagonal Newton step: the repulsion divided by the summed
      // stiffness of the pairs, so close pairs part by a fraction of their
      // distance instead of overshooting into their other neighbours. The
      // stiffness of a pair is taken no closer than stiffnessFloor·σ, else
      // near-coincident flies (where the surface grazes a lattice point)
      // would part by only half their tiny distance per step.
      double rate = s.rate;
      if (adaptive) {
        // Float like the kernel, so both paths take the same decisions.
        const float e = float(ei);
        rate = adaptive->gain[i] = adaptGain(*adaptive, adaptive->gain[i], adaptive->energy[i], e);
        adaptive->energy[i] = e;
      }
      Vec3d move = stiffness > 0.0 ? tangentPart(v, g) * (rate / stiffness) : Vec3d(0.0);
      const double len = move.length();
      if (len > s.maxStep) move *= s.maxStep / len;
      Vec3d q = clampToWindow(p + move, vol.windowExtent());
      const Vec3d gq = reproject(vol, q, s.iso, s.damping, s.reprojections, s.maxStep);
      newPos[i] = Vec3f(q);
      newNormal[i] = Vec3f(normalFromGradient(gq, g.length() > 0 ? -g / g.length() : Vec3d(0, 0, 1)));
      ec += ei;
      mc += (q - p).length();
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
