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

// Uniform cubic B-spline weights and their first and second derivatives
// for the taps at floor(x) - 1 .. floor(x) + 2, t = x - floor(x).
struct Taps {
  double w[4], d[4], dd[4];
  long i[4];
};

Taps taps(double x, size_t n) {
  Taps k;
  // Far outside the grid every tap is the edge sample anyway.
  x = std::clamp(x, -4.0, double(n) + 3.0);
  const double f = std::floor(x), t = x - f, s = 1.0 - t;
  const double t2 = t * t, t3 = t2 * t;
  k.w[0] = s * s * s / 6.0;
  k.w[1] = (3.0 * t3 - 6.0 * t2 + 4.0) / 6.0;
  k.w[2] = (-3.0 * t3 + 3.0 * t2 + 3.0 * t + 1.0) / 6.0;
  k.w[3] = t3 / 6.0;
  k.d[0] = -0.5 * s * s;
  k.d[1] = 1.5 * t2 - 2.0 * t;
  k.d[2] = -1.5 * t2 + t + 0.5;
  k.d[3] = 0.5 * t2;
  k.dd[0] = s;
  k.dd[1] = 3.0 * t - 2.0;
  k.dd[2] = 1.0 - 3.0 * t;
  k.dd[3] = t;
  const long base = long(f) - 1, last = long(n) - 1;
  for (int a = 0; a < 4; ++a) k.i[a] = std::clamp(base + a, 0L, last);
  return k;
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

namespace {

// Catmull–Rom weights and their derivatives, on the taps taps() uses: the
// interpolating cubic through the samples (C1), where the B-spline smooths.
Taps catmullRomTaps(double x, size_t n) {
  Taps k = taps(x, n);
  const double t = std::clamp(x, -4.0, double(n) + 3.0) - std::floor(std::clamp(x, -4.0, double(n) + 3.0));
  const double t2 = t * t, t3 = t2 * t;
  k.w[0] = 0.5 * (-t3 + 2.0 * t2 - t);
  k.w[1] = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
  k.w[2] = 0.5 * (-3.0 * t3 + 4.0 * t2 + t);
  k.w[3] = 0.5 * (t3 - t2);
  k.d[0] = 0.5 * (-3.0 * t2 + 4.0 * t - 1.0);
  k.d[1] = 0.5 * (9.0 * t2 - 10.0 * t);
  k.d[2] = 0.5 * (-9.0 * t2 + 8.0 * t + 1.0);
  k.d[3] = 0.5 * (3.0 * t2 - 2.0 * t);
  k.dd[0] = -3.0 * t + 2.0;
  k.dd[1] = 9.0 * t - 5.0;
  k.dd[2] = -9.0 * t + 4.0;
  k.dd[3] = 3.0 * t - 1.0;
  return k;
}

// Value, gradient and Hessian of the separable cubic with these taps, in
// window units (s: index units per window unit along each axis).
FieldDerivatives sumTaps(const float* data, const std::array<size_t, 3>& dims, const Taps& tx, const Taps& ty,
                         const Taps& tz, const Vec3d& s) {
  const size_t sy = dims[0], sz = dims[0] * dims[1];
  double val = 0, gx = 0, gy = 0, gz = 0, hxx = 0, hyy = 0, hzz = 0, hxy = 0, hxz = 0, hyz = 0;
  for (int c = 0; c < 4; ++c) {
    // Sums over y of (x-filtered rows) for this z tap.
    double a0 = 0, a1 = 0, a2 = 0, b0 = 0, b1 = 0, c0 = 0;
    for (int b = 0; b < 4; ++b) {
      const float* row = data + size_t(ty.i[b]) * sy + size_t(tz.i[c]) * sz;
      const double v0 = row[tx.i[0]], v1 = row[tx.i[1]], v2 = row[tx.i[2]], v3 = row[tx.i[3]];
      const double s0 = tx.w[0] * v0 + tx.w[1] * v1 + tx.w[2] * v2 + tx.w[3] * v3;
      const double s1 = tx.d[0] * v0 + tx.d[1] * v1 + tx.d[2] * v2 + tx.d[3] * v3;
      const double s2 = tx.dd[0] * v0 + tx.dd[1] * v1 + tx.dd[2] * v2 + tx.dd[3] * v3;
      a0 += ty.w[b] * s0;
      a1 += ty.w[b] * s1;
      a2 += ty.w[b] * s2;
      b0 += ty.d[b] * s0;
      b1 += ty.d[b] * s1;
      c0 += ty.dd[b] * s0;
    }
    val += tz.w[c] * a0;
    gx += tz.w[c] * a1;
    gy += tz.w[c] * b0;
    gz += tz.d[c] * a0;
    hxx += tz.w[c] * a2;
    hyy += tz.w[c] * c0;
    hzz += tz.dd[c] * a0;
    hxy += tz.w[c] * b1;
    hxz += tz.d[c] * a1;
    hyz += tz.d[c] * b0;
  }
  FieldDerivatives f;
  f.value = val;
  f.gradient = Vec3d(gx * s[0], gy * s[1], gz * s[2]);
  f.hessian(0, 0) = hxx * s[0] * s[0];
  f.hessian(1, 1) = hyy * s[1] * s[1];
  f.hessian(2, 2) = hzz * s[2] * s[2];
  f.hessian(0, 1) = f.hessian(1, 0) = hxy * s[0] * s[1];
  f.hessian(0, 2) = f.hessian(2, 0) = hxz * s[0] * s[2];
  f.hessian(1, 2) = f.hessian(2, 1) = hyz * s[1] * s[2];
  return f;
}

}  // namespace

FieldDerivatives CurvatureField::derivatives(const Vec3d& w) const {
  const auto& dims = blurred_->dims();
  return sumTaps(blurred_->data(), dims,
                 taps(w[0] * indexPerWindow_[0], dims[0]), taps(w[1] * indexPerWindow_[1], dims[1]),
                 taps(w[2] * indexPerWindow_[2], dims[2]), indexPerWindow_);
}

CubicField::CubicField(const Volume& volume) : data_(volume.dense().data()) {
  dims_ = volume.dims();
  const Vec3d& vw = volume.voxelInWindow();
  indexPerWindow_ = Vec3d(1.0 / vw[0], 1.0 / vw[1], 1.0 / vw[2]);
}

FieldDerivatives CubicField::derivatives(const Vec3d& w) const {
  return sumTaps(data_, dims_, catmullRomTaps(w[0] * indexPerWindow_[0], dims_[0]),
                 catmullRomTaps(w[1] * indexPerWindow_[1], dims_[1]), catmullRomTaps(w[2] * indexPerWindow_[2], dims_[2]),
                 indexPerWindow_);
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
