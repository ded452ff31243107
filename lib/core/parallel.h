// Static-chunk parallel loop over [0, n). Chunks are fixed by n and the
// thread count, and callers only write to per-index or per-chunk outputs that
// they merge in chunk order, so results never depend on scheduling.
#pragma once
#include <algorithm>
#include <atomic>
#include <cstddef>
#include <exception>
#include <thread>
#include <vector>

namespace vf {

// Threads to use when the user gave none (0): the machine's cores.
inline int resolveThreads(int requested) {
  if (requested > 0) return requested;
  unsigned hc = std::thread::hardware_concurrency();
  return hc ? int(hc) : 1;
}

// fn(chunkIndex, begin, end). Returns the number of chunks used.
template <typename Fn>
size_t parallelChunks(size_t n, int threads, size_t chunks, Fn&& fn) {
  chunks = std::max<size_t>(1, std::min(chunks, n));
  threads = std::max(1, std::min<int>(threads, int(chunks)));
  auto run = [&](size_t c) {
    size_t b = n * c / chunks, e = n * (c + 1) / chunks;
    fn(c, b, e);
  };
  if (threads == 1) {
    for (size_t c = 0; c < chunks; ++c) run(c);
    return chunks;
  }
  // An exception escaping a std::thread calls std::terminate. A worker
  // keeps the one it met (a limit, an interrupt, bad input found mid-loop),
  // the others stop at their next chunk, and the caller rethrows the lowest
  // worker's after all have joined.
  std::vector<std::exception_ptr> errors(static_cast<size_t>(threads));
  std::atomic<bool> failed{false};
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t)
    pool.emplace_back([&, t] {
      try {
        for (size_t c = size_t(t); c < chunks && !failed.load(std::memory_order_relaxed); c += size_t(threads))
          run(c);
      } catch (...) {
        errors[size_t(t)] = std::current_exception();
        failed = true;
      }
    });
  for (auto& th : pool) th.join();
  for (const std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
  return chunks;
}

template <typename Fn>
void parallelFor(size_t n, int threads, Fn&& fn) {
  parallelChunks(n, threads, size_t(std::max(1, threads)) * 8,
                 [&](size_t, size_t b, size_t e) { fn(b, e); });
}

}  // namespace vf
