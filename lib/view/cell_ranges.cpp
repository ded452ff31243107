#include "view/cell_ranges.h"

#include <algorithm>
#include <atomic>
#include <map>
#include <mutex>

#include "core/error.h"
#include "core/parallel.h"

namespace vf {

CellRanges::CellRanges(const Volume& volume, int threads) : dims_(volume.dims()) {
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

std::vector<uint8_t> chessboardDistance(const std::vector<uint8_t>& obstacle, const std::array<size_t, 3>& n) {
  const long nx = long(n[0]), ny = long(n[1]), nz = long(n[2]);
  std::vector<uint8_t> d(obstacle.size(), 255);
  for (size_t g = 0; g < d.size(); ++g)
    if (obstacle[g]) d[g] = 0;
  // Pass `dir` = -1 reads the 13 neighbours before an entry in scan order,
  // +1 the 13 after, scanning the other way.
  auto pass = [&](int dir) {
    for (long zi = 0; zi < nz; ++zi)
      for (long yi = 0; yi < ny; ++yi)
        for (long xi = 0; xi < nx; ++xi) {
          const long z = dir < 0 ? zi : nz - 1 - zi, y = dir < 0 ? yi : ny - 1 - yi, x = dir < 0 ? xi : nx - 1 - xi;
          uint8_t& here = d[size_t(x + nx * (y + ny * z))];
          if (here == 0) continue;
          int best = here;
          for (long dz = -1; dz <= 1; ++dz)
            for (long dy = -1; dy <= 1; ++dy)
              for (long dx = -1; dx <= 1; ++dx) {
                const long order = dz * 9 + dy * 3 + dx;  // the neighbour's place in scan order
                if (order == 0 || (order < 0) != (dir < 0)) continue;
                const long a = x + dx, b = y + dy, c = z + dz;
                if (a < 0 || a >= nx || b < 0 || b >= ny || c < 0 || c >= nz) continue;
                best = std::min(best, int(d[size_t(a + nx * (b + ny * c))]) + 1);
              }
          here = uint8_t(std::min(best, 255));
        }
  };
  pass(-1);
  pass(+1);
  return d;
}

namespace {

// The kept entry that matches, else a new one `make` builds, kept with the
// last few (a scene has one or two sets of iso-values; a few more cover the
// preview moving the iso-value back and forth). Under the caller's lock.
template <typename T, typename Match, typename Make>
std::shared_ptr<const T> keptOrMade(std::vector<std::shared_ptr<const T>>& kept, Match&& matches, Make&& make) {
  for (const auto& k : kept)
    if (matches(*k)) return k;
  std::shared_ptr<const T> made = make();
  kept.push_back(made);
  if (kept.size() > 4) kept.erase(kept.begin());
  return made;
}

}  // namespace

std::shared_ptr<const CellRanges::Below> CellRanges::below(const Volume& volume, double level, int threads) const {
  std::lock_guard<std::mutex> lock(belowMutex_);
  return keptOrMade(belows_, [&](const Below& b) { return b.level == level; }, [&] {
    if (volume.dims() != dims_) internalError("CellRanges::below: not the volume the ranges were made from");
    return makeBelow(volume, level, threads);
  });
}

std::shared_ptr<const CellRanges::Below> CellRanges::makeBelow(const Volume& volume, double level, int threads) const {
  auto out = std::make_shared<Below>();
  out->level = level;
  const size_t count = blocks_[0] * blocks_[1] * blocks_[2];
  std::vector<uint8_t> reaches(count);
  for (size_t g = 0; g < count; ++g) reaches[g] = !(double(hi_[g]) < level);
  out->clearance = chessboardDistance(reaches, blocks_);
  out->cells.assign(count * kCellWords, 0);
  const float* data = volume.dense().data();
  const auto& n = dims_;
  const size_t sy = n[0], sz = n[0] * n[1];
  // Only a block that reaches the level has cells that do.
  parallelFor(count, resolveThreads(threads), [&](size_t b, size_t e) {
    for (size_t g = b; g < e; ++g) {
      if (!reaches[g]) continue;
      const size_t i = g % blocks_[0], j = (g / blocks_[0]) % blocks_[1], k = g / (blocks_[0] * blocks_[1]);
      uint64_t* words = out->cells.data() + g * kCellWords;
      for (size_t z = 0; z < kBlock && k * kBlock + z + 1 < n[2]; ++z)
        for (size_t y = 0; y < kBlock && j * kBlock + y + 1 < n[1]; ++y)
          for (size_t x = 0; x < kBlock && i * kBlock + x + 1 < n[0]; ++x) {
            const float* p = data + (i * kBlock + x) + sy * (j * kBlock + y) + sz * (k * kBlock + z);
            const float m = std::max({p[0], p[1], p[sy], p[sy + 1], p[sz], p[sz + 1], p[sz + sy], p[sz + sy + 1]});
            if (!(double(m) < level)) {
              const size_t bit = x + kBlock * (y + kBlock * z);
              words[bit / 64] |= uint64_t(1) << (bit % 64);
            }
          }
    }
  });
  return out;
}

std::shared_ptr<const CellRanges::Shell> CellRanges::shell(const Volume& volume, const std::vector<double>& iso,
                                                           int threads) const {
  std::lock_guard<std::mutex> lock(belowMutex_);
  return keptOrMade(shells_, [&](const Shell& s) { return s.iso == iso; }, [&] {
    if (volume.dims() != dims_) internalError("CellRanges::shell: not the volume the ranges were made from");
    return makeShell(volume, iso, threads);
  });
}

std::shared_ptr<const CellRanges::Shell> CellRanges::makeShell(const Volume& volume, const std::vector<double>& iso,
                                                               int threads) const {
  auto out = std::make_shared<Shell>();
  out->iso = iso;
  const auto& n = dims_;
  if (double(n[0]) * double(n[1]) * double(n[2]) >= 4294967296.0 || iso.empty()) {
    out->complete = false;
  } else {
    // The hair: far above the double walk's rounding of float corners, far
    // below any iso-value step a user sets.
    std::vector<double> lo(iso.size()), hi(iso.size());
    for (size_t k = 0; k < iso.size(); ++k) {
      const double hair = 1e-6 * (std::abs(iso[k]) + 1.0);
      lo[k] = iso[k] - hair;
      hi[k] = iso[k] + hair;
    }
    auto reaches = [&](double mn, double mx) {
      for (size_t k = 0; k < iso.size(); ++k)
        if (!(mn > hi[k]) && !(mx < lo[k])) return true;
      return false;
    };
    const float* data = volume.dense().data();
    const size_t sy = n[0], sz = n[0] * n[1];
    const size_t rows = blocks_[1] * blocks_[2];
    const int t = resolveThreads(threads);
    const size_t chunks = size_t(t) * 4;
    std::vector<std::vector<uint32_t>> parts(chunks);
    // A shell of more than a tenth of the cells (noise at the iso-value)
    // would cost more memory than the walks it shortens are worth: then
    // there is none, and walks run their whole length.
    const size_t cap = (n[0] - 1) * (n[1] - 1) * (n[2] - 1) / 10;
    std::atomic<size_t> listed{0};
    parallelChunks(rows, t, chunks, [&](size_t c, size_t b, size_t e) {
      for (size_t row = b; row < e; ++row)
        for (size_t i = 0; i < blocks_[0]; ++i) {
          if (listed.load(std::memory_order_relaxed) > cap) return;
          const size_t j = row % blocks_[1], k = row / blocks_[1], g = index(i, j, k);
          if (!reaches(lo_[g], hi_[g])) continue;
          const size_t before = parts[c].size();
          for (size_t z = k * kBlock; z < std::min((k + 1) * kBlock, n[2] - 1); ++z)
            for (size_t y = j * kBlock; y < std::min((j + 1) * kBlock, n[1] - 1); ++y)
              for (size_t x = i * kBlock; x < std::min((i + 1) * kBlock, n[0] - 1); ++x) {
                const float* p = data + x + sy * y + sz * z;
                const float c8[8] = {p[0], p[1], p[sy], p[sy + 1], p[sz], p[sz + 1], p[sz + sy], p[sz + sy + 1]};
                const float mn = *std::min_element(c8, c8 + 8), mx = *std::max_element(c8, c8 + 8);
                if (reaches(mn, mx)) parts[c].push_back(uint32_t(x + sy * y + sz * z));
              }
          listed.fetch_add(parts[c].size() - before, std::memory_order_relaxed);
        }
    });
    if (listed.load() > cap) {
      out->complete = false;
    } else {
      for (const auto& part : parts) out->cells.insert(out->cells.end(), part.begin(), part.end());
    }
  }
  return out;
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
