// The solver's thread pool: every item is visited exactly once, and the
// chunks parallel_chunks() hands out are the same ranges whichever thread
// takes them, so per-chunk outputs merged in chunk order do not depend on
// scheduling.
#include "runtime/solver/thread_pool.h"

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <vector>

namespace drape::runtime {
namespace {

TEST(ThreadPool, ParallelForVisitsEveryItemOnce) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    for (int n : {0, 1, 7, 8191, 8192, 20000}) {
      std::vector<std::atomic<int>> visits(static_cast<size_t>(n));
      pool.parallel_for(n, [&](int b, int e) {
        for (int i = b; i < e; ++i) visits[static_cast<size_t>(i)].fetch_add(1);
      });
      for (int i = 0; i < n; ++i) ASSERT_EQ(visits[static_cast<size_t>(i)].load(), 1) << threads << " threads, n " << n;
    }
  }
}

TEST(ThreadPool, ChunksCoverTheRangeInOrderAndDoNotDependOnWhoRunsThem) {
  for (int threads : {1, 2, 3}) {
    ThreadPool pool(threads);
    for (int n : {5, 63, 64, 1000, 16641}) {
      const int grain = 64;
      const int chunks = pool.chunks_for(n, grain);
      ASSERT_GE(chunks, 1);
      ASSERT_LE(chunks, ThreadPool::kChunksPerThread * threads);
      if (threads == 1 || n < grain) {
        EXPECT_EQ(chunks, 1);
      }
      std::vector<std::array<int, 2>> range(static_cast<size_t>(chunks), {-1, -1});
      std::vector<std::atomic<int>> visits(static_cast<size_t>(n));
      pool.parallel_chunks(
          n,
          [&](int c, int b, int e) {
            ASSERT_GE(c, 0);
            ASSERT_LT(c, chunks);
            range[static_cast<size_t>(c)] = {b, e};
            // Uneven work, so that the threads take chunks in no set order.
            volatile double sink = 0.0;
            for (int k = 0; k < (c % 3) * 2000; ++k) sink = sink + k;
            for (int i = b; i < e; ++i) visits[static_cast<size_t>(i)].fetch_add(1);
          },
          grain);
      // Chunk c is the c-th slice of [0, n), as if run in order.
      for (int c = 0; c < chunks; ++c) {
        EXPECT_EQ(range[static_cast<size_t>(c)][0], static_cast<int>(static_cast<long long>(n) * c / chunks));
        EXPECT_EQ(range[static_cast<size_t>(c)][1], static_cast<int>(static_cast<long long>(n) * (c + 1) / chunks));
      }
      for (int i = 0; i < n; ++i) ASSERT_EQ(visits[static_cast<size_t>(i)].load(), 1) << threads << " threads, n " << n;
    }
  }
}

TEST(ThreadPool, ALoopAfterChunksStillSplitsInHalves) {
  // parallel_chunks and parallel_for share the workers: a chunked loop must
  // leave them ready for a plain one, many times over.
  ThreadPool pool(2);
  for (int round = 0; round < 200; ++round) {
    std::atomic<int> sum{0};
    pool.parallel_chunks(1000, [&](int, int b, int e) { sum.fetch_add(e - b); }, 16);
    ASSERT_EQ(sum.load(), 1000);
    std::atomic<int> parts{0}, total{0};
    pool.parallel_for(
        10000,
        [&](int b, int e) {
          parts.fetch_add(1);
          total.fetch_add(e - b);
        },
        1);
    ASSERT_EQ(total.load(), 10000);
    ASSERT_EQ(parts.load(), 2);
  }
}

}  // namespace
}  // namespace drape::runtime
