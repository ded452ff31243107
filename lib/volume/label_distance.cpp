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
  toPatient_ = m;
  toVoxel_ = m.inverse();
  // Neighbouring samples differ by at most twice their distance (-d inside
  // and +d outside meet at the boundary; elsewhere a distance changes no
  // faster than the point moves), so the trilinear field's slope along
  // index axis a is at most c_a = 2·|e_a| per index unit, and its patient
  // gradient, toVoxel_ᵀ·g with |g_a| <= c_a, is at most √3·|toVoxel_ᵀ·diag(c)|.
  openvdb::math::Mat3d b = toVoxel_.transpose();
  for (int a = 0; a < 3; ++a) {
    const double c = 2.0 * Vec3d(m[0][a], m[1][a], m[2][a]).length();
    for (int r = 0; r < 3; ++r) b[r][a] *= c;
  }
  openvdb::math::Mat3d q;
  Vec3d eigen;
  openvdb::math::diagonalizeSymmetricMatrix(b.transpose() * b, q, eigen);
  lipschitz_ = std::sqrt(3.0 * std::max({eigen[0], eigen[1], eigen[2], 0.0})) * (1.0 + 1e-9);
}

std::vector<Vec3d> LabelDistance::cornersAtMost(double level) const {
  // A trilinear value is a mix of its cell's corners, so at() <= level only
  // in cells with a corner at most that (a micrometre more for the float
  // rounding of the mix): the box of those voxels grown by one cell.
  const double below = level + 1e-3 + 1e-6 * std::abs(level);
  std::array<size_t, 3> lo = dims_, hi{0, 0, 0};
  for (size_t k = 0; k < dims_[2]; ++k)
    for (size_t j = 0; j < dims_[1]; ++j) {
      const float* row = values_.data() + dims_[0] * (j + dims_[1] * k);
      for (size_t i = 0; i < dims_[0]; ++i)
        if (row[i] <= below) {
          const size_t ijk[3] = {i, j, k};
          for (size_t a = 0; a < 3; ++a) {
            lo[a] = std::min(lo[a], ijk[a]);
            hi[a] = std::max(hi[a], ijk[a]);
          }
        }
    }
  if (lo[0] > hi[0]) return {};
  Vec3d qlo, qhi;
  for (size_t a = 0; a < 3; ++a) {
    qlo[int(a)] = lo[a] > 0 ? double(lo[a] - 1) : 0.0;
    qhi[int(a)] = double(std::min(hi[a] + 1, dims_[a] - 1));
  }
  std::vector<Vec3d> corners;
  for (int n = 0; n < 8; ++n)
    corners.push_back(patientOrigin_ +
                      toPatient_ * Vec3d(n & 1 ? qhi[0] : qlo[0], n & 2 ? qhi[1] : qlo[1], n & 4 ? qhi[2] : qlo[2]));
  return corners;
}

double LabelDistance::at(const Vec3d& lps) const {
  const Vec3d q = toVoxel_ * (lps - patientOrigin_);
  for (int a = 0; a < 3; ++a)
    if (q[a] < 0.0 || q[a] > double(dims_[size_t(a)] - 1)) return far_;
  return trilinearAt(values_.data(), dims_, q[0], q[1], q[2]);
}

bool LabelDistance::ballBeyond(const Vec3d& lps, double radiusMm, double level, bool above) const {
  auto beyond = [&](double lo, double hi) { return above ? lo > level : hi <= level; };
  const Vec3d q = toVoxel_ * (lps - patientOrigin_);
  bool outsideBox = false, insideBox = true;
  double lo[3], hi[3];
  for (int a = 0; a < 3; ++a) {
    const double r = radiusMm * Vec3d(toVoxel_[a][0], toVoxel_[a][1], toVoxel_[a][2]).length();
    const double top = double(dims_[size_t(a)] - 1);
    lo[a] = q[a] - r;
    hi[a] = q[a] + r;
    if (hi[a] < 0.0 || lo[a] > top) outsideBox = true;
    if (lo[a] < 0.0 || hi[a] > top) insideBox = false;
  }
  if (outsideBox) return beyond(far_, far_);
  if (!insideBox) return false;
  // The float samples and their mix round; a micrometre covers it.
  const double v = at(lps), spread = lipschitz_ * radiusMm + 1e-3 + 1e-6 * std::abs(v);
  if (beyond(v - spread, v + spread)) return true;
  // The slope bound is loose near the boundary: a trilinear value lies
  // between its cell's corners, so the samples of the cells the ball's
  // index box touches bound it to within a cell.
  size_t from[3], to[3];
  for (int a = 0; a < 3; ++a) {
    const size_t last = dims_[size_t(a)] - 1;
    from[a] = std::min(size_t(lo[a]), last > 0 ? last - 1 : 0);
    to[a] = std::min(size_t(hi[a]) + 1, last);
  }
  if (double(to[0] - from[0] + 1) * double(to[1] - from[1] + 1) * double(to[2] - from[2] + 1) > 4096.0) return false;
  double mn = std::numeric_limits<double>::infinity(), mx = -mn;
  for (size_t k = from[2]; k <= to[2]; ++k)
    for (size_t j = from[1]; j <= to[1]; ++j)
      for (size_t i = from[0]; i <= to[0]; ++i) {
        const double s = values_[i + dims_[0] * (j + dims_[1] * k)];
        mn = std::min(mn, s);
        mx = std::max(mx, s);
      }
  const double slack = 1e-3 + 1e-6 * std::max(std::abs(mn), std::abs(mx));
  return beyond(mn - slack, mx + slack);
}

}  // namespace vf
