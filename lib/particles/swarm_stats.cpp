#include "particles/swarm_stats.h"

#include <algorithm>
#include <atomic>
#include <cmath>

#include "core/parallel.h"
#include "particles/cell_grid.h"

namespace vf {

double particleSpacing(const Swarm& swarm, int threads) {
  const size_t n = swarm.size();
  if (n < 2) return 0.0;
  // Flies cover a surface, so n flies over an area A sit about sqrt(A / n)
  // apart; the bounding box's largest face stands in for A to size the search
  // cell, which doubles until most samples find a neighbour. The cell is
  // several spacings wide because only a few thousand flies are queried
  // while the grid's row offsets grow with the cells: at a cell of one
  // spacing they would cost more than the whole ID buffer.
  Vec3f lo = swarm.position[0], hi = lo;
  for (const auto& p : swarm.position) {
    lo = minComponent(lo, p);
    hi = maxComponent(hi, p);
  }
  const Vec3f ext = hi - lo;
  const double face = std::max({double(ext[0]) * ext[1], double(ext[1]) * ext[2], double(ext[0]) * ext[2], 1e-12});
  double cell = 8.0 * std::sqrt(face / double(n));
  const size_t samples = std::min<size_t>(n, 4096), stride = n / samples;
  for (int attempt = 0; attempt < 12; ++attempt, cell *= 2.0) {
    CellGrid grid;
    grid.build(swarm.position, float(cell), threads);
    std::vector<double> nearest(samples, -1.0);
    parallelFor(samples, threads, [&](size_t b, size_t e) {
      for (size_t s = b; s < e; ++s) {
        const size_t i = s * stride;
        const Vec3f p = swarm.position[i];
        double best = cell * cell;
        bool found = false;
        grid.forEachNear(p, [&](uint32_t j, const Vec3f& q) {
          if (j == i) return;
          const double d = double((q - p).lengthSqr());
          if (d < best && d > 0.0) { best = d; found = true; }
        });
        if (found) nearest[s] = std::sqrt(best);
      }
    });
    std::vector<double> got;
    for (double d : nearest)
      if (d >= 0) got.push_back(d);
    if (got.size() * 10 < samples * 9) continue;
    std::nth_element(got.begin(), got.begin() + long(got.size() / 2), got.end());
    return got[got.size() / 2];
  }
  return 0.0;
}

size_t countOffSurface(const Swarm& s, const Volume& vol, double isoNormalised, double voxels, int threads) {
  const double reach = voxels * vol.meanVoxelInWindow();
  // Samples from 1/64 of the reach outwards, so a thin sliver of surface
  // right at the fly is found as well as one a voxel away.
  const double fractions[] = {1.0 / 64, 1.0 / 16, 1.0 / 8, 0.25, 0.375, 0.5, 0.625, 0.75, 0.875, 1.0};
  std::vector<size_t> counts(size_t(resolveThreads(threads)) * 8, 0);
  parallelChunks(s.size(), resolveThreads(threads), counts.size(), [&](size_t c, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const Vec3d p(s.position[i]);
      Vec3d n(s.normal[i]);
      if (!(n.length() > 0)) n = Vec3d(0, 0, 1);
      n.normalize();
      Vec3d g0;
      const double f0 = vol.surfaceSample(p, g0) - isoNormalised;
      // Within a hundredth of a voxel to first order: on the surface, even
      // where it only touches the line (a face of the window, where the
      // clamped field mirrors itself and has no sign change).
      if (std::abs(f0) <= 0.01 * g0.length() * vol.meanVoxelInWindow()) continue;
      bool crosses = false;
      for (double t : fractions)
        for (double side : {-1.0, 1.0}) {
          const double f = vol.surfaceValue(p + n * (side * t * reach)) - isoNormalised;
          crosses = crosses || (f >= 0.0) != (f0 >= 0.0);
        }
      if (!crosses) ++counts[c];
    }
  });
  size_t total = 0;
  for (size_t c : counts) total += c;
  return total;
}

}  // namespace vf
