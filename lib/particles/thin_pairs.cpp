#include "particles/thin_pairs.h"

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "core/parallel.h"
#include "particles/cell_grid.h"

namespace vf {

size_t thinClosePairs(Swarm& swarm, double factor, double h, int threads, const std::vector<float>* flySpacing) {
  const size_t n = swarm.size();
  if (n < 2 || !(factor > 0) || !(h > 0)) return 0;
  auto spacingOf = [&](size_t i) { return flySpacing ? double((*flySpacing)[i]) : h; };
  CellGrid grid;
  // Per-fly spacings are at most h, so cells of max(factor, 1)·h hold every
  // pair and every crowd neighbour.
  grid.build(swarm.position, float(std::max(factor, 1.0) * h), threads);
  struct Pair {
    double d;
    uint32_t i, j;
  };
  // A fixed chunk count keeps the pair lists the same for any thread count.
  const size_t chunks = 64;
  std::vector<std::vector<Pair>> found(chunks);
  std::vector<uint32_t> crowd(n, 0);
  parallelChunks(n, threads, chunks, [&](size_t c, size_t b, size_t e) {
    for (size_t i = b; i < e; ++i) {
      const openvdb::math::Vec3d p(swarm.position[i]);
      const double hi = spacingOf(i);
      grid.forEachNear(swarm.position[i], [&](uint32_t j, const Vec3f& qf) {
        if (j == i) return;
        const double d = (openvdb::math::Vec3d(qf) - p).length();
        if (d < hi) ++crowd[i];
        if (j > i && d < factor * std::min(hi, spacingOf(j))) found[c].push_back({d, uint32_t(i), j});
      });
    }
  });
  std::vector<Pair> pairs;
  for (auto& f : found) pairs.insert(pairs.end(), f.begin(), f.end());
  std::sort(pairs.begin(), pairs.end(), [](const Pair& a, const Pair& b) {
    return a.d != b.d ? a.d < b.d : (a.i != b.i ? a.i < b.i : a.j < b.j);
  });
  std::vector<uint8_t> keep(n, 1);
  size_t removed = 0;
  for (const Pair& p : pairs) {
    if (!keep[p.i] || !keep[p.j]) continue;
    keep[crowd[p.j] >= crowd[p.i] ? p.j : p.i] = 0;
    ++removed;
  }
  if (removed) swarm.compact(keep);
  return removed;
}

}  // namespace vf
