#include "core/parallel_for.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

namespace shoal {
namespace {

// Every index is visited exactly once, for any split.
TEST(ParallelFor, CoversRangeOnce) {
  for (int threads : {1, 2, 3}) {
    for (int64_t chunk : {0, 1, 5, 64, 100000}) {
      for (int64_t n : {0, 1, 7, 1000}) {
        std::vector<std::atomic<int>> hits(n);
        parallel_for(n, {threads, chunk}, [&](int64_t b, int64_t e) {
          ASSERT_LE(0, b);
          ASSERT_LE(b, e);
          ASSERT_LE(e, n);
          for (int64_t i = b; i < e; ++i) hits[i].fetch_add(1);
        });
        for (int64_t i = 0; i < n; ++i)
          ASSERT_EQ(hits[i].load(), 1) << "threads " << threads << " chunk " << chunk << " i " << i;
      }
    }
  }
}

// The chunk boundaries are those asked for.
TEST(ParallelFor, ChunksHaveRequestedSize) {
  std::vector<std::atomic<int64_t>> starts(10);
  for (auto& s : starts) s = -1;
  parallel_for(95, {2, 10}, [&](int64_t b, int64_t e) {
    starts[b / 10] = b;
    EXPECT_EQ(e, std::min<int64_t>(b + 10, 95));
  });
  for (int c = 0; c < 10; ++c) EXPECT_EQ(starts[c].load(), c * 10);
}

// The validated form: the body runs on every chunk when every check passes and on none when
// one fails, whichever thread checked which chunk (under the tsan preset too).
TEST(ParallelFor, CheckThenForRunsTheBodyOnlyWhenEveryCheckPasses) {
  for (int threads : {1, 2, 3}) {
    for (int64_t bad : {int64_t{-1}, int64_t{0}, int64_t{517}, int64_t{999}}) {
      std::vector<std::atomic<int>> hits(1000);
      const bool ran = parallel_check_then_for(
          1000, {threads, 37}, [&](int64_t b, int64_t e) { return !(bad >= b && bad < e); },
          [&](int64_t b, int64_t e) {
            for (int64_t i = b; i < e; ++i) ++hits[i];
          });
      EXPECT_EQ(ran, bad < 0) << "threads " << threads << " bad " << bad;
      for (int64_t i = 0; i < 1000; ++i)
        ASSERT_EQ(hits[i].load(), bad < 0 ? 1 : 0) << "threads " << threads << " i " << i;
    }
  }
}

}  // namespace
}  // namespace shoal
