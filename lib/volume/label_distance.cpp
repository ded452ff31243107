#include "volume/label_distance.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <unordered_set>

#include "core/error.h"
#include "volume/resample.h"
#include "volume/trilinear.h"

namespace vf {

namespace {

// 1-D squared distance transform of f (n samples `step` apart) into d.
void transform1d(const double* f, double* d, size_t n, double step, std::vector<size_t>& v, std::vector<double>& z) {
  const double inf = std::numeric_limits<double>::infinity();
  v.assign(n, 0);
  z.assign(n + 1, 0.0);
  size_t k = 0;
  size_t first = n;
  for (size_t q = 0; q < n; ++q)
    if (f[q] < inf) { first = q; break; }
  if (first == n) {
    std::fill(d, d + n, inf);
    return;
  }
  v[0] = first;
  z[0] = -inf;
  z[1] = inf;
  auto pos = [&](size_t q) { return double(q) * step; };
  for (size_t q = first + 1; q < n; ++q) {
    if (!(f[q] < inf)) continue;
    double s;
    for (;;) {
      const size_t p = v[k];
      s = ((f[q] + pos(q) * pos(q)) - (f[p] + pos(p) * pos(p))) / (2.0 * (pos(q) - pos(p)));
      if (s <= z[k] && k > 0) { --k; continue; }
      break;
    }
    if (s <= z[k]) {  // k == 0: q replaces the first parabola
      v[0] = q;
      z[0] = -inf;
      z[1] = inf;
      continue;
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = inf;
  }
  k = 0;
  for (size_t q = 0; q < n; ++q) {
    while (z[k + 1] < pos(q)) ++k;
    const double dq = pos(q) - pos(v[k]);
    d[q] = dq * dq + f[v[k]];
  }
}

// Squared distance (mm²) from every voxel of the box to the nearest voxel with
// mask set; infinity when there is none.
std::vector<double> squaredDistance(const std::vector<uint8_t>& mask, const std::array<size_t, 3>& n,
                                    const Vec3d& spacing) {
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<double> g(mask.size());
  for (size_t i = 0; i < mask.size(); ++i) g[i] = mask[i] ? 0.0 : inf;
  std::vector<double> line, out;
  std::vector<size_t> v;
  std::vector<double> z;
  const size_t stride[3] = {1, n[0], n[0] * n[1]};
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3, c = (a + 2) % 3;
    line.resize(n[size_t(a)]);
    out.resize(n[size_t(a)]);
    for (size_t j = 0; j < n[size_t(b)]; ++j)
      for (size_t k = 0; k < n[size_t(c)]; ++k) {
        const size_t base = j * stride[b] + k * stride[c];
        for (size_t i = 0; i < n[size_t(a)]; ++i) line[i] = g[base + i * stride[a]];
        transform1d(line.data(), out.data(), n[size_t(a)], spacing[a], v, z);
        for (size_t i = 0; i < n[size_t(a)]; ++i) g[base + i * stride[a]] = out[i];
      }
  }
  return g;
}

}  // namespace

LabelDistance::LabelDistance(const VoxelData& labels, const std::vector<int64_t>& values, double reachMm,
                             const ResourceLimits& limits, const std::string& what) {
  const std::unordered_set<int64_t> want(values.begin(), values.end());
  const auto& d = labels.dims;
  std::array<size_t, 3> lo{d[0], d[1], d[2]}, hi{0, 0, 0};
  for (size_t k = 0; k < d[2]; ++k)
    for (size_t j = 0; j < d[1]; ++j)
      for (size_t i = 0; i < d[0]; ++i)
        if (want.count(int64_t(std::llround(labels.values[i + d[0] * (j + d[1] * k)])))) {
          const size_t ijk[3] = {i, j, k};
          for (int a = 0; a < 3; ++a) {
            lo[size_t(a)] = std::min(lo[size_t(a)], ijk[a]);
            hi[size_t(a)] = std::max(hi[size_t(a)], ijk[a]);
          }
        }
  if (lo[0] > hi[0]) badInput(what + ": its labels select no voxel");
  spacing_ = labels.spacing;
  for (int a = 0; a < 3; ++a) {
    const size_t grow = size_t(std::ceil(std::abs(reachMm) / labels.spacing[a])) + 2;
    lo_[size_t(a)] = lo[size_t(a)] > grow ? lo[size_t(a)] - grow : 0;
    const size_t top = std::min(hi[size_t(a)] + grow, d[size_t(a)] - 1);
    dims_[size_t(a)] = top - lo_[size_t(a)] + 1;
  }
  const size_t count = dims_[0] * dims_[1] * dims_[2];
  limits.checkMemory(what + ": the distance to its labels", double(count) * 21.0, "a smaller margin_mm or label map");
  std::vector<uint8_t> in(count);
  for (size_t k = 0; k < dims_[2]; ++k)
    for (size_t j = 0; j < dims_[1]; ++j)
      for (size_t i = 0; i < dims_[0]; ++i) {
        const size_t src = (lo_[0] + i) + d[0] * ((lo_[1] + j) + d[1] * (lo_[2] + k));
        in[i + dims_[0] * (j + dims_[1] * k)] = want.count(int64_t(std::llround(labels.values[src]))) ? 1 : 0;
      }
  const std::vector<double> toIn = squaredDistance(in, dims_, spacing_);
  std::vector<uint8_t> out(count);
  for (size_t i = 0; i < count; ++i) out[i] = !in[i];
  const std::vector<double> toOut = squaredDistance(out, dims_, spacing_);
  const double voxel = std::max({spacing_[0], spacing_[1], spacing_[2]});
  far_ = std::abs(reachMm) + voxel;
  values_.resize(count);
  for (size_t i = 0; i < count; ++i) {
    const double v = in[i] ? -std::sqrt(toOut[i]) : std::sqrt(toIn[i]);
    // No voxel outside within the box: deep inside; say so by a large value.
    values_[i] = float(std::isfinite(v) ? std::clamp(v, -1e6, 1e6) : (in[i] ? -far_ : far_));
  }
  // Patient point -> continuous index of the box.
  origin_ = labels.origin;
  patientOrigin_ = voxelToPatient(labels, Vec3d(double(lo_[0]), double(lo_[1]), double(lo_[2])));
  const Vec3d e0 = voxelToPatient(labels, Vec3d(double(lo_[0]) + 1, double(lo_[1]), double(lo_[2]))) - patientOrigin_;
  const Vec3d e1 = voxelToPatient(labels, Vec3d(double(lo_[0]), double(lo_[1]) + 1, double(lo_[2]))) - patientOrigin_;
  const Vec3d e2 = voxelToPatient(labels, Vec3d(double(lo_[0]), double(lo_[1]), double(lo_[2]) + 1)) - patientOrigin_;
  openvdb::math::Mat3d m;
  for (int r = 0; r < 3; ++r) {
    m[r][0] = e0[r];
    m[r][1] = e1[r];
    m[r][2] = e2[r];
  }
  toVoxel_ = m.inverse();
}

double LabelDistance::at(const Vec3d& lps) const {
  const Vec3d q = toVoxel_ * (lps - patientOrigin_);
  for (int a = 0; a < 3; ++a)
    if (q[a] < 0.0 || q[a] > double(dims_[size_t(a)] - 1)) return far_;
  return trilinearAt(values_.data(), dims_, q[0], q[1], q[2]);
}

}  // namespace vf
