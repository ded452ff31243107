#include "volume/blurred_volume.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <map>
#include <mutex>
#include <sstream>
#include <utility>

#include "core/error.h"
#include "core/parallel.h"

namespace vf {

std::vector<float> gaussianTaps(double sigma) {
  if (!(sigma > 0.0)) return {1.0f};
  const int radius = std::max(1, int(std::ceil(3.0 * sigma)));
  std::vector<double> w(size_t(radius) + 1);
  double sum = 0.0;
  for (int t = 0; t <= radius; ++t) {
    w[size_t(t)] = std::exp(-0.5 * double(t) * double(t) / (sigma * sigma));
    sum += t == 0 ? w[0] : 2.0 * w[size_t(t)];
  }
  std::vector<float> out(w.size());
  for (size_t t = 0; t < w.size(); ++t) out[t] = float(w[t] / sum);
  return out;
}

namespace {

using Dims = std::array<size_t, 3>;

// Along x: each row is copied into a buffer padded with its edge values.
void blurX(const float* in, float* out, const Dims& d, const std::vector<float>& w, int threads) {
  const size_t nx = d[0], rows = d[1] * d[2];
  const size_t r = w.size() - 1;
  parallelFor(rows, threads, [&](size_t b, size_t e) {
    std::vector<float> pad(nx + 2 * r);
    for (size_t row = b; row < e; ++row) {
      const float* src = in + row * nx;
      float* dst = out + row * nx;
      std::fill(pad.begin(), pad.begin() + ptrdiff_t(r), src[0]);
      std::copy(src, src + nx, pad.begin() + ptrdiff_t(r));
      std::fill(pad.begin() + ptrdiff_t(r + nx), pad.end(), src[nx - 1]);
      const float* p = pad.data() + r;
      for (size_t i = 0; i < nx; ++i) {
        float acc = w[0] * p[i];
        for (size_t t = 1; t <= r; ++t) acc += w[t] * (p[i - t] + p[i + t]);
        dst[i] = acc;
      }
    }
  });
}

// Along an outer axis (y: stride nx, within a slice; z: stride nx*ny):
// whole x-rows are combined, so the inner loop is contiguous and vectorises.
// rowOf(outer, m) gives the start of row m along the blurred axis.
void blurOuter(const float* in, float* out, const Dims& d, int axis, const std::vector<float>& w,
               int threads) {
  const size_t nx = d[0], ny = d[1], nz = d[2];
  const long r = long(w.size()) - 1;
  const long n = long(axis == 1 ? ny : nz);
  // Work unit: one output row (j, k).
  parallelFor(ny * nz, threads, [&](size_t b, size_t e) {
    std::vector<const float*> src(size_t(2 * r + 1));
    for (size_t row = b; row < e; ++row) {
      const size_t j = row % ny, k = row / ny;
      const long m = long(axis == 1 ? j : k);
      for (long t = -r; t <= r; ++t) {
        const size_t c = size_t(std::clamp(m + t, 0L, n - 1));
        src[size_t(t + r)] = axis == 1 ? in + (c + ny * k) * nx : in + (j + ny * c) * nx;
      }
      float* dst = out + row * nx;
      const float* mid = src[size_t(r)];
      for (size_t i = 0; i < nx; ++i) dst[i] = w[0] * mid[i];
      for (long t = 1; t <= r; ++t) {
        const float* lo = src[size_t(r - t)];
        const float* hi = src[size_t(r + t)];
        const float wt = w[size_t(t)];
        for (size_t i = 0; i < nx; ++i) dst[i] += wt * (lo[i] + hi[i]);
      }
    }
  });
}

}  // namespace

std::vector<float> gaussianBlurDense(const float* values, const Dims& d, const std::array<double, 3>& sigma,
                                     int threads) {
  threads = resolveThreads(threads);
  const size_t n = d[0] * d[1] * d[2];
  // Passes ping-pong between two buffers; the first reads the input itself.
  std::vector<float> a, b;
  const float* src = values;
  for (int axis = 0; axis < 3; ++axis) {
    if (!(sigma[size_t(axis)] > 0.0) || d[size_t(axis)] < 2) continue;
    std::vector<float>& dst = src == a.data() ? b : a;
    dst.resize(n);
    const std::vector<float> w = gaussianTaps(sigma[size_t(axis)]);
    if (axis == 0) blurX(src, dst.data(), d, w, threads);
    else blurOuter(src, dst.data(), d, axis, w, threads);
    src = dst.data();
  }
  if (src == values) return std::vector<float>(values, values + n);
  return src == a.data() ? std::move(a) : std::move(b);
}

BlurredVolume::BlurredVolume(const Volume& v, double sigma, int threads)
    : sigma_(sigma), dims_(v.dims()) {
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) {
    std::ostringstream o;
    o << "blur scale σ = " << sigma << " voxels: must be zero (no blur) or positive";
    badInput(o.str());
  }
  const auto start = std::chrono::steady_clock::now();
  const Vec3d& sp = v.spacing();
  const double finest = std::min({sp[0], sp[1], sp[2]});
  for (int a = 0; a < 3; ++a) axisSigma_[size_t(a)] = sigma * finest / sp[a];
  if (sigma > 0.0) {
    owned_ = gaussianBlurDense(v.dense().data(), dims_, axisSigma_, threads);
    data_ = owned_.data();
  } else {
    data_ = v.dense().data();
  }
  seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

namespace {

struct CacheEntry {
  std::shared_future<std::shared_ptr<const BlurredVolume>> value;
};

// The session's blurred copies, by (volume, σ). Keys hold the volume's grid
// weakly, so an entry never outlives the volume's identity and is dropped at
// the next call once the volume has gone.
struct BlurCache {
  using Key = std::pair<std::weak_ptr<const void>, double>;
  struct Less {
    bool operator()(const Key& a, const Key& b) const {
      if (a.first.owner_before(b.first)) return true;
      if (b.first.owner_before(a.first)) return false;
      return a.second < b.second;
    }
  };
  std::mutex mutex;
  std::map<Key, CacheEntry, Less> entries;

  void sweepLocked() {
    for (auto it = entries.begin(); it != entries.end();)
      it = it->first.first.expired() ? entries.erase(it) : std::next(it);
  }
};

}  // namespace

std::shared_ptr<const BlurredVolume> blurredVolume(Session& session, const Volume& v, double sigma, int threads,
                                                   bool* computed) {
  if (!(sigma >= 0.0) || !std::isfinite(sigma)) {
    std::ostringstream o;
    o << "blur scale σ = " << sigma << " voxels: must be zero (no blur) or positive";
    badInput(o.str());
  }
  if (computed) *computed = false;
  BlurCache& c = session.resource<BlurCache>();
  const BlurCache::Key key{std::weak_ptr<const void>(v.gridHandle()), sigma};
  std::promise<std::shared_ptr<const BlurredVolume>> promise;
  std::shared_future<std::shared_ptr<const BlurredVolume>> pending;
  {
    std::lock_guard<std::mutex> lock(c.mutex);
    c.sweepLocked();
    auto it = c.entries.find(key);
    if (it != c.entries.end()) pending = it->second.value;
    else c.entries[key] = CacheEntry{promise.get_future().share()};
  }
  // Cached, or being computed by another caller: wait outside the lock.
  if (pending.valid()) return pending.get();
  try {
    auto blurred = std::make_shared<const BlurredVolume>(v, sigma, threads);
    promise.set_value(blurred);
    if (computed) *computed = true;
    return blurred;
  } catch (...) {
    promise.set_exception(std::current_exception());
    std::lock_guard<std::mutex> lock(c.mutex);
    c.entries.erase(key);
    throw;
  }
}

void clearBlurCache(Session& session) {
  BlurCache& c = session.resource<BlurCache>();
  std::lock_guard<std::mutex> lock(c.mutex);
  c.entries.clear();
}

size_t blurCacheSize(Session& session) {
  BlurCache& c = session.resource<BlurCache>();
  std::lock_guard<std::mutex> lock(c.mutex);
  c.sweepLocked();
  return c.entries.size();
}

}  // namespace vf
