#include "particles/pair_energy.h"

#include <algorithm>
#include <cmath>

#include "core/random.h"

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

}  // namespace vf
