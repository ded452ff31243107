#include "stats/quality.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/parallel.h"
#include "neighbours/cell_grid.h"

namespace vf {

SwarmQuality measureSwarm(const Swarm& s, const Volume& vol, double iso, int threads, double searchRadius) {
  SwarmQuality q;
  q.particles = s.size();
  if (s.size() == 0) return q;
  const double voxel = vol.meanVoxelInWindow();
  // Neighbours sit about Δx apart; four times that finds every fly's nearest
  // one except on isolated specks, which are counted as isolated instead.
  if (searchRadius <= 0) searchRadius = s.locationStep > 0 ? 4.0 * s.locationStep : 8.0 * voxel;
  CellGrid grid;
  grid.build(s.position, float(searchRadius), threads);
  const size_t n = s.size();
  std::vector<double> err(n), nn(n);
  parallelFor(n, threads, [&](size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3d p(s.position[i]);
      const double g = vol.gradient(p).length();
      const double f = std::abs(double(vol.value(p)) - iso);
      err[i] = g > 0 ? f / g / voxel : std::numeric_limits<double>::infinity();
      double best = std::numeric_limits<double>::infinity();
      grid.forEachNear(s.position[i], [&](uint32_t j, const Vec3f& r) {
        if (j == i) return;
        best = std::min(best, double((s.position[i] - r).lengthSqr()));
      });
      const double d = std::sqrt(best);
      nn[i] = d <= searchRadius ? d : -1.0;
    }
  });
  // Fixed-order sums: identical for any thread count.
  double se = 0, sum = 0, sum2 = 0;
  size_t counted = 0;
  const Vec3d ext = vol.windowExtent();
  for (size_t i = 0; i < n; ++i) {
    const Vec3f& p = s.position[i];
    const double tol = 1e-6;  // flies clamped to the border are inside
    q.outside += p[0] < -tol || p[1] < -tol || p[2] < -tol || p[0] > ext[0] + tol || p[1] > ext[1] + tol ||
                 p[2] > ext[2] + tol;
    se += err[i];
    q.surfaceErrorMax = std::max(q.surfaceErrorMax, err[i]);
    if (nn[i] < 0) { ++q.isolated; continue; }
    sum += nn[i];
    sum2 += nn[i] * nn[i];
    ++counted;
  }
  q.surfaceErrorMean = se / double(n);
  std::vector<double> sorted(err);
  const size_t k = std::min(n - 1, size_t(0.99 * double(n)));
  std::nth_element(sorted.begin(), sorted.begin() + long(k), sorted.end());
  q.surfaceErrorP99 = sorted[k];
  if (counted) {
    q.nnMean = sum / double(counted);
    const double var = std::max(0.0, sum2 / double(counted) - q.nnMean * q.nnMean);
    q.nnCv = q.nnMean > 0 ? std::sqrt(var) / q.nnMean : 0;
  }
  return q;
}

}  // namespace vf
