#include "volume/cubic_field.h"

#include <algorithm>
#include <cmath>

#include "volume/volume.h"

namespace vf {

CubicTaps bsplineTaps(double x, size_t n) {
  CubicTaps k;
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

// The interpolating cubic through the samples (C1), where the B-spline
// smooths: the same taps, other weights.
CubicTaps catmullRomTaps(double x, size_t n) {
  CubicTaps k = bsplineTaps(x, n);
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

FieldDerivatives cubicTapSum(const float* data, const std::array<size_t, 3>& dims, const CubicTaps& tx, const CubicTaps& ty,
                             const CubicTaps& tz, const Vec3d& s) {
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

CubicField::CubicField(const Volume& volume) : data_(volume.dense().data()) {
  dims_ = volume.dims();
  const Vec3d& vw = volume.voxelInWindow();
  indexPerWindow_ = Vec3d(1.0 / vw[0], 1.0 / vw[1], 1.0 / vw[2]);
}

FieldDerivatives CubicField::derivatives(const Vec3d& w) const {
  return cubicTapSum(data_, dims_, catmullRomTaps(w[0] * indexPerWindow_[0], dims_[0]),
                 catmullRomTaps(w[1] * indexPerWindow_[1], dims_[1]), catmullRomTaps(w[2] * indexPerWindow_[2], dims_[2]),
                 indexPerWindow_);
}

namespace {

// The value and first-derivative Catmull–Rom weights of catmullRomTaps (the
// same expressions, so the same numbers) and the clamped tap indices.
struct ValueTaps {
  double w[4], d[4];
  size_t i[4];
};

ValueTaps catmullRomValueTaps(double x, size_t n) {
  ValueTaps k;
  x = std::clamp(x, -4.0, double(n) + 3.0);
  const double f = std::floor(x), t = x - f;
  const double t2 = t * t, t3 = t2 * t;
  k.w[0] = 0.5 * (-t3 + 2.0 * t2 - t);
  k.w[1] = 0.5 * (3.0 * t3 - 5.0 * t2 + 2.0);
  k.w[2] = 0.5 * (-3.0 * t3 + 4.0 * t2 + t);
  k.w[3] = 0.5 * (t3 - t2);
  k.d[0] = 0.5 * (-3.0 * t2 + 4.0 * t - 1.0);
  k.d[1] = 0.5 * (9.0 * t2 - 10.0 * t);
  k.d[2] = 0.5 * (-9.0 * t2 + 8.0 * t + 1.0);
  k.d[3] = 0.5 * (3.0 * t2 - 2.0 * t);
  const long base = long(f) - 1, last = long(n) - 1;
  for (int a = 0; a < 4; ++a) k.i[a] = size_t(std::clamp(base + a, 0L, last));
  return k;
}

}  // namespace

double CubicField::valueGradient(const Vec3d& w, Vec3d& gradient) const {
  const ValueTaps tx = catmullRomValueTaps(w[0] * indexPerWindow_[0], dims_[0]);
  const ValueTaps ty = catmullRomValueTaps(w[1] * indexPerWindow_[1], dims_[1]);
  const ValueTaps tz = catmullRomValueTaps(w[2] * indexPerWindow_[2], dims_[2]);
  const size_t sy = dims_[0], sz = dims_[0] * dims_[1];
  double val = 0, gx = 0, gy = 0, gz = 0;
  for (int c = 0; c < 4; ++c) {
    double a0 = 0, a1 = 0, b0 = 0;
    for (int b = 0; b < 4; ++b) {
      const float* row = data_ + ty.i[b] * sy + tz.i[c] * sz;
      const double v0 = row[tx.i[0]], v1 = row[tx.i[1]], v2 = row[tx.i[2]], v3 = row[tx.i[3]];
      const double s0 = tx.w[0] * v0 + tx.w[1] * v1 + tx.w[2] * v2 + tx.w[3] * v3;
      const double s1 = tx.d[0] * v0 + tx.d[1] * v1 + tx.d[2] * v2 + tx.d[3] * v3;
      a0 += ty.w[b] * s0;
      a1 += ty.w[b] * s1;
      b0 += ty.d[b] * s0;
    }
    val += tz.w[c] * a0;
    gx += tz.w[c] * a1;
    gy += tz.w[c] * b0;
    gz += tz.d[c] * a0;
  }
  gradient = Vec3d(gx * indexPerWindow_[0], gy * indexPerWindow_[1], gz * indexPerWindow_[2]);
  return val;
}

double CubicField::valueAtIndex(double x, double y, double z) const {
  const ValueTaps tx = catmullRomValueTaps(x, dims_[0]), ty = catmullRomValueTaps(y, dims_[1]),
                  tz = catmullRomValueTaps(z, dims_[2]);
  const size_t sy = dims_[0], sz = dims_[0] * dims_[1];
  double val = 0;
  for (int c = 0; c < 4; ++c) {
    double a0 = 0;
    for (int b = 0; b < 4; ++b) {
      const float* row = data_ + ty.i[b] * sy + tz.i[c] * sz;
      a0 += ty.w[b] * (tx.w[0] * double(row[tx.i[0]]) + tx.w[1] * double(row[tx.i[1]]) +
                       tx.w[2] * double(row[tx.i[2]]) + tx.w[3] * double(row[tx.i[3]]));
    }
    val += tz.w[c] * a0;
  }
  return val;
}

}  // namespace vf
