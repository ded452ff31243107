#include "volume/off_surface.h"

#include <atomic>
#include <cmath>

#include "core/parallel.h"

namespace vf {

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
      const double f0 = double(vol.value(p)) - isoNormalised;
      // Within a hundredth of a voxel to first order: on the surface, even
      // where it only touches the line (a face of the window, where the
      // clamped field mirrors itself and has no sign change).
      if (std::abs(f0) <= 0.01 * vol.gradient(p).length() * vol.meanVoxelInWindow()) continue;
      bool crosses = false;
      for (double t : fractions)
        for (double side : {-1.0, 1.0}) {
          const double f = double(vol.value(p + n * (side * t * reach))) - isoNormalised;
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
