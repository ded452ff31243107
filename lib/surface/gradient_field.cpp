#include "surface/gradient_field.h"

#include <algorithm>
#include <cmath>

#include "volume/volume.h"

namespace vf {

GradientField::GradientField(const Volume& volume) : data_(volume.dense().data()), dims_(volume.dims()) {
  const Vec3d& vw = volume.voxelInWindow();
  indexPerWindow_ = Vec3d(1.0 / vw[0], 1.0 / vw[1], 1.0 / vw[2]);
}

FieldDerivatives GradientField::derivatives(const Vec3d& w) const {
  FieldDerivatives out;
  size_t c[3];
  double t[3];
  for (int a = 0; a < 3; ++a) {
    const size_t n = dims_[a];
    const double x = std::clamp(w[a] * indexPerWindow_[a], 0.0, double(n - 1));
    c[a] = n > 1 ? std::min(size_t(x), n - 2) : 0;
    t[a] = n > 1 ? x - double(c[a]) : 0.0;
  }
  const size_t sy = dims_[0], sz = dims_[0] * dims_[1];
  // Per corner: value and central-difference gradient (index units; one
  // sided at the border, as Volume::gradient clamps).
  double v[8];
  Vec3d g[8];
  for (int q = 0; q < 8; ++q) {
    size_t p[3] = {c[0] + (q & 1), c[1] + ((q >> 1) & 1), c[2] + ((q >> 2) & 1)};
    for (int a = 0; a < 3; ++a) p[a] = std::min(p[a], dims_[a] - 1);
    const size_t i = p[0] + p[1] * sy + p[2] * sz;
    v[q] = data_[i];
    const size_t step[3] = {1, sy, sz};
    for (int a = 0; a < 3; ++a) {
      const size_t lo = p[a] > 0 ? i - step[a] : i, hi = p[a] + 1 < dims_[a] ? i + step[a] : i;
      const double span = double((p[a] + 1 < dims_[a] ? 1 : 0) + (p[a] > 0 ? 1 : 0));
      g[q][a] = span > 0 ? (double(data_[hi]) - double(data_[lo])) / span : 0.0;
    }
  }
  // Trilinear weights and their derivatives along each axis.
  double wv = 0;
  Vec3d grad(0.0);
  Mat3d jac = Mat3d::zero();  // jac(a, b) = d grad_a / d x_b
  for (int q = 0; q < 8; ++q) {
    const int bx = q & 1, by = (q >> 1) & 1, bz = (q >> 2) & 1;
    const double fx = bx ? t[0] : 1 - t[0], fy = by ? t[1] : 1 - t[1], fz = bz ? t[2] : 1 - t[2];
    const double dx = bx ? 1 : -1, dy = by ? 1 : -1, dz = bz ? 1 : -1;
    const double wq = fx * fy * fz;
    const double dw[3] = {dx * fy * fz, fx * dy * fz, fx * fy * dz};
    wv += wq * v[q];
    grad += g[q] * wq;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) jac(a, b) += g[q][a] * dw[b];
  }
  const Vec3d& s = indexPerWindow_;
  out.value = wv;
  out.gradient = Vec3d(grad[0] * s[0], grad[1] * s[1], grad[2] * s[2]);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) out.hessian(a, b) = 0.5 * (jac(a, b) + jac(b, a)) * s[a] * s[b];
  return out;
}

}  // namespace vf
