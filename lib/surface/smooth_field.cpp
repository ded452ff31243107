#include "surface/smooth_field.h"

#include <algorithm>
#include <cmath>

#include "core/parallel.h"

namespace vf {

namespace crossfield {

double fieldReliability(double kappa1, double kappa2, double epsilon) {
  if (!std::isfinite(kappa1) || !std::isfinite(kappa2)) return 0.0;
  if (std::abs(kappa1) < epsilon && std::abs(kappa2) < epsilon) return 0.0;
  // |s| = (2/π) |atan((κ1 + κ2) / (κ1 − κ2))|, written with atan2 so the
  // umbilic case κ1 = κ2 (|s| = 1) needs no division by zero.
  const double s = M_2_PI * std::atan2(std::abs(kappa1 + kappa2), std::abs(kappa1 - kappa2));
  return 1.0 - std::abs(2.0 * (s - 0.5));
}

Vec3d fixedTangent(const Vec3d& n) {
  // The coordinate axis least aligned with n always has a tangent part.
  const Vec3d an(std::abs(n[0]), std::abs(n[1]), std::abs(n[2]));
  const Vec3d axis = an[0] <= an[1] && an[0] <= an[2] ? Vec3d(1, 0, 0) : an[1] <= an[2] ? Vec3d(0, 1, 0) : Vec3d(0, 0, 1);
  return tangentUnit(axis, n, Vec3d(1, 0, 0));
}

Vec3d initialDirection(const Vec3d& k1, const Vec3d& k2, const Vec3d& n) {
  const Vec3d fixed = fixedTangent(n);
  const Vec3d second = tangentUnit(k2, n, Vec3d(0.0));
  const Vec3d fromSecond = second.lengthSqr() > 0 ? tangentUnit(second.cross(n), n, fixed) : fixed;
  return tangentUnit(k1, n, fromSecond);
}

}  // namespace crossfield

using namespace crossfield;

SmoothFieldStepResult smoothFieldStepReference(const SmoothFieldSettings& s, const CellGrid& grid,
                                               const std::vector<Vec3f>& position,
                                               const std::vector<Vec3f>& normal, const std::vector<float>& rho,
                                               const std::vector<Vec3f>& d1, std::vector<Vec3f>& newD1,
                                               int threads, bool update) {
  const size_t n = d1.size();
  if (update) newD1.resize(n);
  const double r2 = s.radius * s.radius;
  constexpr double kDegrees = 180.0 / M_PI;
  // A fixed chunk count keeps the figure's sums identical for any thread count.
  const size_t chunks = 64;
  std::vector<double> angle(chunks, 0.0), weight(chunks, 0.0);
  std::vector<size_t> pairs(chunks, 0);
  parallelChunks(n, threads, chunks, [&](size_t c, size_t b, size_t e) {
    double ac = 0.0, wc = 0.0;
    size_t pc = 0;
    for (size_t i = b; i < e; ++i) {
      const Vec3f pi = position[i];
      const Vec3d ni(normal[i]), di(d1[i]);
      // Eq. 5.14: ρ_i d_i1 + Σ_j ρ_j d'_jl over the immediate neighbours
      // (no distance weight: the thesis assumes evenly spread flies).
      Vec3d sum = di * double(rho[i]);
      grid.forEachNear(pi, [&](uint32_t j, const Vec3f& q) {
        if (j == i || double((q - pi).lengthSqr()) >= r2) return;
        const Vec3d nj(normal[j]);
        // A neighbour whose normal faces away lies on another sheet (and the
        // rotation of eq. 5.13 degenerates at c = −1).
        if (ni.dot(nj) <= 0.0) return;
        const Vec3d a = rotateIntoPlane(Vec3d(d1[j]), nj, ni);
        double cosine;
        const Vec3d best = closestOfCross(di, a, ni, &cosine);
        const double w = double(rho[j]);
        sum += best * w;
        ac += w * acosUnit(cosine);
        wc += w;
        ++pc;
      });
      // Back into the tangent plane (rounding) and to unit length; a fly
      // with no reliable weight at all keeps its direction.
      if (update) newD1[i] = Vec3f(tangentUnit(sum, ni, di));
    }
    angle[c] = ac * kDegrees;
    weight[c] = wc;
    pairs[c] = pc;
  });
  SmoothFieldStepResult r;
  for (size_t c = 0; c < chunks; ++c) {
    r.smoothness += angle[c];
    r.weight += weight[c];
    r.pairs += pairs[c];
  }
  r.smoothness = r.weight > 0 ? r.smoothness / r.weight : 0.0;
  return r;
}

void crossFieldSecond(const std::vector<Vec3f>& normal, const std::vector<Vec3f>& d1, std::vector<Vec3f>& d2,
                      int threads) {
  d2.resize(d1.size());
  parallelFor(d1.size(), threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3d t = Vec3d(normal[i]).cross(Vec3d(d1[i]));
      const double l = t.length();
      d2[i] = l > 0 ? Vec3f(t / l) : Vec3f(0.0f);
    }
  });
}

}  // namespace vf
