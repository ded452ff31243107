#include "particles/quality.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <utility>
#include <vector>

#include "core/parallel.h"
#include "particles/cell_grid.h"

namespace vf {

namespace {

// Angle of a tangent vector in the plane's basis, folded to [0, π): grid axes
// and neighbour directions are lines, not arrows.
double lineAngle(const Vec3d& v, const Vec3d& t1, const Vec3d& t2) {
  double a = std::atan2(v.dot(t2), v.dot(t1));
  if (a < 0) a += M_PI;
  return a >= M_PI ? a - M_PI : a;
}

double lineDistance(double a, double b) {
  const double d = std::abs(a - b);
  return std::min(d, M_PI - d);
}

struct LatticeCount { double hits = 0, expected = 0; };

// Axes more than 60° out of the tangent plane project to short, unstable
// directions; they are left out of both the observed and the random share.
constexpr double kMinProjection = 0.5;

LatticeCount latticeAt(const Vec3d& normal, const Vec3d& p, const std::array<Vec3d, kLatticeNeighbours>& q, int count) {
  LatticeCount c;
  const double nl = normal.length();
  if (nl <= 0 || count == 0) return c;
  const Vec3d n = normal / nl;
  const int least = std::abs(n[0]) <= std::abs(n[1]) && std::abs(n[0]) <= std::abs(n[2]) ? 0
                    : (std::abs(n[1]) <= std::abs(n[2]) ? 1 : 2);
  Vec3d e(0.0);
  e[least] = 1.0;
  Vec3d t1 = e - n * n.dot(e);
  t1.normalize();
  const Vec3d t2 = n.cross(t1);
  const double half = kLatticeDegrees * M_PI / 180.0;
  std::vector<double> axes;
  for (int a = 0; a < 3; ++a) {
    Vec3d u(0.0);
    u[a] = 1.0;
    u -= n * n[a];
    if (u.length() >= kMinProjection) axes.push_back(lineAngle(u, t1, t2));
  }
  if (axes.empty()) return c;
  // The random share: the measure of the union of ±half around every axis
  // line, over π. Intervals are cut at 0/π and merged.
  std::vector<std::pair<double, double>> iv;
  for (double a : axes) {
    double lo = a - half, hi = a + half;
    if (lo < 0) { iv.push_back({lo + M_PI, M_PI}); lo = 0; }
    if (hi > M_PI) { iv.push_back({0, hi - M_PI}); hi = M_PI; }
    iv.push_back({lo, hi});
  }
  std::sort(iv.begin(), iv.end());
  double covered = 0, curLo = iv[0].first, curHi = iv[0].second;
  for (size_t k = 1; k < iv.size(); ++k) {
    if (iv[k].first > curHi) { covered += curHi - curLo; curLo = iv[k].first; curHi = iv[k].second; }
    else curHi = std::max(curHi, iv[k].second);
  }
  covered += curHi - curLo;
  const double share = covered / M_PI;
  for (int k = 0; k < count; ++k) {
    const Vec3d d = q[k] - p;
    const Vec3d t = d - n * n.dot(d);
    // A neighbour across a thin sheet lies along the normal: no direction on the page.
    if (t.length() < kMinProjection * d.length()) continue;
    const double a = lineAngle(t, t1, t2);
    bool hit = false;
    for (double x : axes) hit = hit || lineDistance(a, x) <= half;
    c.hits += hit ? 1.0 : 0.0;
    c.expected += share;
  }
  return c;
}

}  // namespace

SwarmQuality measurePoints(const std::vector<Vec3f>& position, const std::vector<Vec3f>& normal, double searchRadius,
                           int threads) {
  SwarmQuality q;
  const size_t n = position.size();
  q.particles = n;
  if (n == 0 || !(searchRadius > 0)) return q;
  CellGrid grid;
  grid.build(position, float(searchRadius), threads);
  std::vector<double> nn(n);
  std::vector<LatticeCount> lattice(n);
  const bool haveNormals = normal.size() == n;
  // Per fly, the angle (degrees) to each of its nearest neighbours' normals;
  // NaN where there is no such neighbour.
  std::vector<std::array<float, kLatticeNeighbours>> angles(haveNormals ? n : 0);
  parallelFor(n, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      // The kLatticeNeighbours nearest, by (distance², index) so ties break
      // the same way for any thread count.
      std::array<std::pair<float, uint32_t>, kLatticeNeighbours> best;
      best.fill({std::numeric_limits<float>::infinity(), UINT32_MAX});
      grid.forEachNear(position[i], [&](uint32_t j, const Vec3f& r) {
        if (j == i) return;
        const std::pair<float, uint32_t> c{(position[i] - r).lengthSqr(), j};
        if (!(c < best.back())) return;
        best.back() = c;
        for (size_t k = best.size() - 1; k > 0 && best[k] < best[k - 1]; --k) std::swap(best[k], best[k - 1]);
      });
      const double d = std::sqrt(double(best[0].first));
      nn[i] = d <= searchRadius ? d : -1.0;
      if (!haveNormals) continue;
      std::array<Vec3d, kLatticeNeighbours> qs;
      int count = 0;
      angles[i].fill(std::numeric_limits<float>::quiet_NaN());
      const Vec3d ni(normal[i]);
      const double li = ni.length();
      for (const auto& c : best)
        if (c.second != UINT32_MAX && std::sqrt(double(c.first)) <= searchRadius) {
          const Vec3d nj(normal[c.second]);
          const double lj = nj.length();
          if (li > 0 && lj > 0)
            angles[i][size_t(count)] =
                float(std::acos(std::clamp(ni.dot(nj) / (li * lj), -1.0, 1.0)) * (180.0 / M_PI));
          qs[count++] = Vec3d(position[c.second]);
        }
      lattice[i] = latticeAt(ni, Vec3d(position[i]), qs, count);
    }
  });
  // Fixed-order sums: identical for any thread count.
  double sum = 0, sum2 = 0, hits = 0, expected = 0;
  std::vector<double> measured;
  measured.reserve(n);
  for (size_t i = 0; i < n; ++i) {
    hits += lattice[i].hits;
    expected += lattice[i].expected;
    if (nn[i] < 0) { ++q.isolated; continue; }
    sum += nn[i];
    sum2 += nn[i] * nn[i];
    measured.push_back(nn[i]);
  }
  q.lattice = expected > 0 ? hits / expected : 0.0;
  if (haveNormals) {
    // Pooled in fly order, so the percentiles do not depend on the threads.
    std::vector<float> pool;
    pool.reserve(n * 2);
    for (const auto& a : angles)
      for (float x : a)
        if (!std::isnan(x)) pool.push_back(x);
    if (!pool.empty()) {
      auto at = [&](double f) {
        const size_t k = std::min(pool.size() - 1, size_t(f * double(pool.size())));
        std::nth_element(pool.begin(), pool.begin() + long(k), pool.end());
        return double(pool[k]);
      };
      q.normalAngleMedianDeg = at(0.5);
      q.normalAngleP90Deg = at(0.9);
    }
  }
  const size_t counted = measured.size();
  if (!counted) return q;
  q.nnMean = sum / double(counted);
  const double var = std::max(0.0, sum2 / double(counted) - q.nnMean * q.nnMean);
  q.nnCv = q.nnMean > 0 ? std::sqrt(var) / q.nnMean : 0;
  std::vector<double> sorted(measured);
  std::nth_element(sorted.begin(), sorted.begin() + long(counted / 2), sorted.end());
  q.nnMedian = sorted[counted / 2];
  size_t clumps = 0, holes = 0;
  for (double d : measured) {
    clumps += d < 0.5 * q.nnMedian;
    holes += d > 1.5 * q.nnMedian;
  }
  q.nnClumps = double(clumps) / double(counted);
  q.nnHoles = double(holes) / double(counted);
  return q;
}

SwarmQuality measureSwarm(const Swarm& s, const Volume& vol, double iso, int threads, double searchRadius) {
  if (s.size() == 0) return SwarmQuality{};
  const double voxel = vol.meanVoxelInWindow();
  // Neighbours sit about Δx apart; four times that finds every fly's nearest
  // one except on isolated specks, which are counted as isolated instead.
  if (searchRadius <= 0) searchRadius = s.locationStep > 0 ? 4.0 * s.locationStep : 8.0 * voxel;
  SwarmQuality q = measurePoints(s.position, s.normal, searchRadius, threads);
  const size_t n = s.size();
  std::vector<double> err(n);
  parallelFor(n, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3d p(s.position[i]);
      Vec3d gp;
      const double f = std::abs(vol.surfaceSample(p, gp) - iso);
      const double g = gp.length();
      err[i] = g > 0 ? f / g / voxel : std::numeric_limits<double>::infinity();
    }
  });
  double se = 0;
  const Vec3d ext = vol.windowExtent();
  for (size_t i = 0; i < n; ++i) {
    const Vec3f& p = s.position[i];
    const double tol = 1e-6;  // flies clamped to the border are inside
    q.outside += p[0] < -tol || p[1] < -tol || p[2] < -tol || p[0] > ext[0] + tol || p[1] > ext[1] + tol ||
                 p[2] > ext[2] + tol;
    se += err[i];
    q.surfaceErrorMax = std::max(q.surfaceErrorMax, err[i]);
  }
  q.surfaceErrorMean = se / double(n);
  std::vector<double> sorted(err);
  const size_t k = std::min(n - 1, size_t(0.99 * double(n)));
  std::nth_element(sorted.begin(), sorted.begin() + long(k), sorted.end());
  q.surfaceErrorP99 = sorted[k];
  return q;
}

}  // namespace vf
