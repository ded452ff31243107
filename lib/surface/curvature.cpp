#include "surface/curvature.h"

#include <algorithm>
#include <cmath>

namespace vf {

double shapeIndex(double kappa1, double kappa2) {
  // (2/π) arctan((κ2+κ1)/(κ2-κ1)) with κ2-κ1 ≤ 0 equals -(2/π) atan2(κ1+κ2, κ1-κ2),
  // which also covers the umbilic κ1 = κ2 (±1, or 0 when both are 0).
  const double hi = std::max(kappa1, kappa2), lo = std::min(kappa1, kappa2);
  return -(2.0 / M_PI) * std::atan2(hi + lo, hi - lo);
}

double fieldReliability(double kappa1, double kappa2, double epsilon) {
  if (std::abs(kappa1) < epsilon && std::abs(kappa2) < epsilon) return 0.0;
  const double s = shapeIndex(kappa1, kappa2);
  return 1.0 - std::abs(2.0 * (std::abs(s) - 0.5));
}

namespace {

// Outer product helpers on openvdb's row-major Mat3 (m(i, j) = row i, col j).
Mat3d projector(const Vec3d& n) {
  Mat3d p = Mat3d::identity();
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) p(i, j) -= n[i] * n[j];
  return p;
}

double quad(const Mat3d& h, const Vec3d& a, const Vec3d& b) {
  double s = 0.0;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) s += a[i] * h(i, j) * b[j];
  return s;
}

// An orthonormal tangent pair (u, v) with (u, v, n) right-handed.
void tangentBasis(const Vec3d& n, Vec3d& u, Vec3d& v) {
  const Vec3d a = std::abs(n[0]) <= std::abs(n[1]) && std::abs(n[0]) <= std::abs(n[2]) ? Vec3d(1, 0, 0)
                  : std::abs(n[1]) <= std::abs(n[2])                               ? Vec3d(0, 1, 0)
                                                                                     : Vec3d(0, 0, 1);
  u = a.cross(n);
  u.normalize();
  v = n.cross(u);
}

}  // namespace

Mat3d geometryTensor(const Vec3d& g, const Mat3d& h) {
  const double len = g.length();
  if (!(len > 0.0)) return Mat3d::zero();
  const Mat3d p = projector(-g / len);
  Mat3d out = p * h * p;
  out *= -1.0 / len;
  return out;
}

CurvatureData curvatureFromDerivatives(const Vec3d& g, const Mat3d& h, double epsilon, const Vec3d* tangentTo) {
  CurvatureData c;
  const double len = g.length();
  if (!(len > 1e-300) || !std::isfinite(len)) {
    if (tangentTo) tangentBasis(*tangentTo, c.k1, c.k2);
    return c;
  }
  const Vec3d n = -g / len;
  Vec3d u, v;
  tangentBasis(n, u, v);
  // G's tangent block: u, v lie in the tangent plane, so P u = u.
  const double a = -quad(h, u, u) / len, b = -quad(h, u, v) / len, d = -quad(h, v, v) / len;
  const double mean = 0.5 * (a + d), half = 0.5 * (a - d);
  const double rad = std::sqrt(half * half + b * b);
  c.kappa1 = mean + rad;
  c.kappa2 = mean - rad;
  // Eigenvector of κ1: (κ1 - d, b) and (b, κ1 - a) both solve it; take the
  // longer for accuracy (both vanish only at an umbilic, where any is right).
  double ex = c.kappa1 - d, ey = b;
  if (std::abs(b) + std::abs(c.kappa1 - a) > std::abs(ex) + std::abs(ey)) ex = b, ey = c.kappa1 - a;
  const double elen = std::sqrt(ex * ex + ey * ey);
  if (elen > 0.0) c.k1 = (u * ex + v * ey) / elen;
  else c.k1 = u;
  c.k2 = n.cross(c.k1);
  if (tangentTo) {
    const Vec3d& m = *tangentTo;
    Vec3d p1 = c.k1 - m * c.k1.dot(m);
    if (p1.length() < 1e-6) p1 = c.k2.cross(m);  // k1 along the given normal: use k2's plane
    if (p1.length() < 1e-12) tangentBasis(m, p1, c.k2);
    p1.normalize();
    c.k1 = p1;
    c.k2 = m.cross(p1);
  }
  c.shapeIndex = shapeIndex(c.kappa1, c.kappa2);
  c.rho = fieldReliability(c.kappa1, c.kappa2, epsilon);
  c.valid = true;
  return c;
}

CurvatureField::CurvatureField(Session& session, const Volume& volume, double sigma, int threads) {
  // computed_ has its own initialiser, so set it here, after the members.
  blurred_ = blurredVolume(session, volume, sigma, threads, &computed_);
  const Vec3d& vw = volume.voxelInWindow();
  indexPerWindow_ = Vec3d(1.0 / vw[0], 1.0 / vw[1], 1.0 / vw[2]);
}

CurvatureField::CurvatureField(const Volume& volume, std::shared_ptr<const BlurredVolume> blurred)
    : blurred_(std::move(blurred)) {
  const Vec3d& vw = volume.voxelInWindow();
  indexPerWindow_ = Vec3d(1.0 / vw[0], 1.0 / vw[1], 1.0 / vw[2]);
}

FieldDerivatives CurvatureField::derivatives(const Vec3d& w) const {
  const auto& dims = blurred_->dims();
  return cubicTapSum(blurred_->data(), dims,
                 bsplineTaps(w[0] * indexPerWindow_[0], dims[0]), bsplineTaps(w[1] * indexPerWindow_[1], dims[1]),
                 bsplineTaps(w[2] * indexPerWindow_[2], dims[2]), indexPerWindow_);
}

CurvatureData CurvatureField::at(const Vec3d& w, double epsilon) const {
  const FieldDerivatives f = derivatives(w);
  return curvatureFromDerivatives(f.gradient, f.hessian, epsilon);
}

CurvatureData CurvatureField::at(const Vec3d& w, const Vec3d& normal, double epsilon) const {
  const FieldDerivatives f = derivatives(w);
  return curvatureFromDerivatives(f.gradient, f.hessian, epsilon, &normal);
}

}  // namespace vf
