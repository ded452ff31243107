#include "view/cell_ranges.h"

#include <algorithm>
#include <map>
#include <mutex>

#include "core/parallel.h"

namespace vf {

CellRanges::CellRanges(const Volume& volume, int threads) {
  const auto& n = volume.dims();
  for (int a = 0; a < 3; ++a) blocks_[a] = n[a] >= 2 ? (n[a] - 2) / kBlock + 1 : 0;
  const size_t count = blocks_[0] * blocks_[1] * blocks_[2];
  lo_.assign(count, 0.0f);
  hi_.assign(count, 0.0f);
  if (count == 0) return;
  const float* data = volume.dense().data();
  const size_t sy = n[0], sz = n[0] * n[1];
  // One task per row of blocks along x: each writes only its own entries.
  parallelFor(blocks_[1] * blocks_[2], resolveThreads(threads), [&](size_t b, size_t e) {
    for (size_t row = b; row < e; ++row) {
      const size_t j = row % blocks_[1], k = row / blocks_[1];
      const size_t y0 = j * kBlock, y1 = std::min(y0 + kBlock, n[1] - 1);
      const size_t z0 = k * kBlock, z1 = std::min(z0 + kBlock, n[2] - 1);
      for (size_t i = 0; i < blocks_[0]; ++i) {
        const size_t x0 = i * kBlock, x1 = std::min(x0 + kBlock, n[0] - 1);
        float mn = data[x0 + sy * y0 + sz * z0], mx = mn;
        for (size_t z = z0; z <= z1; ++z)
          for (size_t y = y0; y <= y1; ++y) {
            const float* p = data + sy * y + sz * z;
            for (size_t x = x0; x <= x1; ++x) {
              mn = std::min(mn, p[x]);
              mx = std::max(mx, p[x]);
            }
          }
        lo_[index(i, j, k)] = mn;
        hi_[index(i, j, k)] = mx;
      }
    }
  });
}

namespace {

struct CellRangeCache {
  using Key = std::weak_ptr<const void>;
  std::mutex mutex;
  std::map<Key, std::shared_ptr<const CellRanges>, std::owner_less<Key>> entries;
};

}  // namespace

std::shared_ptr<const CellRanges> cellRanges(Session& session, const Volume& volume, int threads) {
  // A volume without a grid handle has no identity to key on: not cached.
  if (!volume.gridHandle()) return std::make_shared<const CellRanges>(volume, threads);
  CellRangeCache& c = session.resource<CellRangeCache>();
  const CellRangeCache::Key key(volume.gridHandle());
  // Made under the lock: it takes a few milliseconds once per volume, and
  // two views asking at once would otherwise both make it.
  std::lock_guard<std::mutex> lock(c.mutex);
  for (auto it = c.entries.begin(); it != c.entries.end();)
    it = it->first.expired() ? c.entries.erase(it) : std::next(it);
  auto& slot = c.entries[key];
  if (!slot) slot = std::make_shared<const CellRanges>(volume, threads);
  return slot;
}

}  // namespace vf
