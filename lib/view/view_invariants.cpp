#include "view/view_invariants.h"

#include <algorithm>
#include <cstring>
#include <deque>
#include <mutex>

#include "core/parallel.h"
#include "core/session.h"
#include "particles/swarm.h"
#include "particles/swarm_stats.h"
#include "view/visibility.h"
#include "volume/volume.h"

namespace vf {

namespace {

// splitmix64's finaliser over the words of the arrays: cheap (a few ms for
// a million flies) and every bit of every coordinate reaches the digest.
uint64_t mix(uint64_t h, uint64_t w) {
  h ^= w + 0x9e3779b97f4a7c15ull + (h << 6) + (h >> 2);
  h ^= h >> 30;
  h *= 0xbf58476d1ce4e5b9ull;
  h ^= h >> 27;
  return h;
}

// Chunks of a fixed size, digested side by side and then in order: a view
// at a million flies digests 26 MB, which one thread took 10 ms over.
uint64_t digestOf(uint64_t h, const std::vector<Vec3f>& v, int threads) {
  const size_t bytes = v.size() * sizeof(Vec3f), words = bytes / 8;
  constexpr size_t kChunkWords = size_t(1) << 16;
  const size_t chunks = (words + kChunkWords - 1) / kChunkWords;
  const auto* p = reinterpret_cast<const unsigned char*>(v.data());
  std::vector<uint64_t> part(chunks);
  parallelFor(chunks, resolveThreads(threads), [&](size_t b, size_t e) {
    for (size_t c = b; c < e; ++c) {
      // Four lanes over alternate words: one chain of mixes waits on each
      // multiply, four keep the core busy.
      uint64_t x[4] = {mix(0x5157u, c), mix(0x5158u, c), mix(0x5159u, c), mix(0x515au, c)};
      const size_t first = c * kChunkWords, end = std::min(words, first + kChunkWords);
      size_t i = first;
      for (; i + 4 <= end; i += 4)
        for (size_t l = 0; l < 4; ++l) {
          uint64_t w;
          std::memcpy(&w, p + 8 * (i + l), 8);
          x[l] = mix(x[l], w);
        }
      for (; i < end; ++i) {
        uint64_t w;
        std::memcpy(&w, p + 8 * i, 8);
        x[0] = mix(x[0], w);
      }
      part[c] = mix(mix(mix(x[0], x[1]), x[2]), x[3]);
    }
  });
  for (uint64_t x : part) h = mix(h, x);
  uint64_t tail = 0;
  // An empty swarm's data() may be null, which memcpy must not see even for 0 bytes.
  if (bytes > 8 * words) std::memcpy(&tail, p + 8 * words, bytes - 8 * words);
  return mix(mix(h, tail), v.size());
}

struct Key {
  uint64_t digest = 0;
  std::weak_ptr<const void> volume;  // expired: the volume is gone, so is the entry's use
  const void* volumeAddress = nullptr;
  std::vector<double> iso;
  bool matches(const Key& o) const {
    return digest == o.digest && volumeAddress == o.volumeAddress && (!volumeAddress || !volume.expired()) &&
           iso == o.iso;
  }
};

template <class T>
struct Cache {
  std::mutex mutex;
  std::deque<std::pair<Key, std::shared_ptr<T>>> entries;

  template <class Make>
  std::shared_ptr<T> get(const Key& key, Make&& make) {
    std::lock_guard<std::mutex> lock(mutex);
    for (const auto& [k, v] : entries)
      if (k.matches(key)) return v;
    // Made under the lock: two views asking at once would otherwise both make it.
    auto v = make();
    entries.emplace_back(key, v);
    while (entries.size() > kMaxCachedSwarms) entries.pop_front();
    return v;
  }
};

// Entries fill in under their own lock. A view reads only anchors found
// before it took the entry, and fills touch only unfound ones, so readers
// and a later fill never meet on one fly.
struct GrowingAnchors {
  std::mutex mutex;
  SurfaceAnchors anchors;
};

struct InvariantsCache : Cache<SwarmInvariants> {};
struct AnchorsCache : Cache<GrowingAnchors> {};

std::shared_ptr<SwarmInvariants> makeInvariants(const Swarm& swarm, const Volume* volume, int threads) {
  auto out = std::make_shared<SwarmInvariants>();
  out->spacing = particleSpacing(swarm, threads);
  if (volume) out->facing = facingNormals(swarm, *volume, threads);
  return out;
}

}  // namespace

uint64_t fliesDigest(const Swarm& swarm, int threads) {
  return digestOf(digestOf(0x5157u, swarm.position, threads), swarm.normal, threads);
}

std::shared_ptr<const SwarmInvariants> swarmInvariants(Session* session, const Swarm& swarm, uint64_t digest,
                                                       const Volume* volume, int threads) {
  if (!session || (volume && !volume->gridHandle()))
    return makeInvariants(swarm, volume, threads);
  Key key;
  key.digest = digest;
  if (volume) {
    key.volume = volume->gridHandle();
    key.volumeAddress = volume->gridHandle().get();
  }
  return session->resource<InvariantsCache>().get(key, [&] { return makeInvariants(swarm, volume, threads); });
}

std::shared_ptr<const SurfaceAnchors> cachedSurfaceAnchors(Session* session, const Swarm& swarm, uint64_t digest,
                                                           const Volume& volume,
                                                           const std::vector<double>& iso,
                                                           const std::vector<uint8_t>& want, int threads) {
  if (!session || !volume.gridHandle()) {
    auto out = std::make_shared<SurfaceAnchors>();
    findSurfaceAnchors(volume, iso, swarm.position, &want, threads, *out);
    return out;
  }
  Key key;
  key.digest = digest;
  key.volume = volume.gridHandle();
  key.volumeAddress = volume.gridHandle().get();
  key.iso = iso;
  const std::shared_ptr<GrowingAnchors> entry =
      session->resource<AnchorsCache>().get(key, [] { return std::make_shared<GrowingAnchors>(); });
  // The entry's lock orders the fill before this view's reads.
  {
    std::lock_guard<std::mutex> lock(entry->mutex);
    findSurfaceAnchors(volume, iso, swarm.position, &want, threads, entry->anchors);
  }
  return std::shared_ptr<const SurfaceAnchors>(entry, &entry->anchors);
}

}  // namespace vf
