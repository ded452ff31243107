// parallelChunks / parallelFor (core/parallel.h): the chunking is fixed by n
// and the thread count, and an exception in a worker reaches the caller
// instead of terminating the process.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>
#include <vector>

#include "core/error.h"
#include "core/parallel.h"

TEST(Parallel, ChunksCoverTheRangeOnceWhateverTheThreadCount) {
  for (int threads : {1, 2, 5}) {
    std::vector<int> hits(1001, 0);
    const size_t used = vf::parallelChunks(hits.size(), threads, 16, [&](size_t, size_t b, size_t e) {
      for (size_t i = b; i < e; ++i) ++hits[i];
    });
    EXPECT_EQ(used, 16u);
    for (int h : hits) ASSERT_EQ(h, 1);
  }
}

TEST(Parallel, ExceptionInAWorkerReachesTheCaller) {
  for (int threads : {1, 2, 4}) {
    SCOPED_TRACE(threads);
    std::atomic<int> ran{0};
    try {
      vf::parallelChunks(100, threads, 20, [&](size_t c, size_t, size_t) {
        ++ran;
        if (c == 7) vf::badInput("chunk 7", "refused");
      });
      FAIL() << "no exception";
    } catch (const vf::Error& e) {
      EXPECT_EQ(e.kind(), vf::ErrorKind::BadInput);
      EXPECT_STREQ(e.what(), "chunk 7: refused");
    }
    EXPECT_GE(ran.load(), 1);
    EXPECT_THROW(vf::parallelFor(50, threads, [](size_t, size_t) { throw std::runtime_error("x"); }),
                 std::runtime_error);
  }
}
