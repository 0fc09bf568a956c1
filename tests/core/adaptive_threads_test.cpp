#include "core/adaptive_threads.h"

#include <gtest/gtest.h>

#include <chrono>

namespace shoal {
namespace {

// A clock the test moves: each call advances it by the duration the scenario gives its
// thread count, so the choices are a pure function of the scenario.
struct FakeClock {
  using duration = std::chrono::nanoseconds;
  using rep = duration::rep;
  using period = duration::period;
  using time_point = std::chrono::time_point<FakeClock>;
  static inline time_point t{};
  static time_point now() { return t; }
};

using Governor = BasicAdaptiveThreads<FakeClock>;

// Runs `calls` calls where one thread takes one_us and the full count takes many_us.
int64_t calls_on_one(Governor& g, int64_t calls, int one_us, int many_us) {
  int64_t on_one = 0;
  for (int64_t i = 0; i < calls; ++i)
    g.run([&](int threads) {
      on_one += threads == 1;
      FakeClock::t += std::chrono::microseconds(threads == 1 ? one_us : many_us);
    });
  return on_one;
}

TEST(AdaptiveThreads, KeepsAllThreadsWhenTheyAreFaster) {
  Governor g;
  g.configure(2, true);
  const int64_t on_one = calls_on_one(g, 100000, 100, 55);
  EXPECT_EQ(g.preferred_threads(), 2);
  // Only the probes ran on one thread: kProbeSeconds each, their gaps doubling from
  // kFirstGap, so well under 2 % of the calls.
  EXPECT_GT(on_one, 0);
  EXPECT_LT(on_one, 100000 / 50);
  EXPECT_EQ(g.calls(), 100000);
  EXPECT_EQ(g.calls_on_several_threads(), 100000 - on_one);
}

TEST(AdaptiveThreads, DropsToOneThreadWhenThatIsFasterAndComesBack) {
  Governor g;
  g.configure(2, true);
  // Loaded: two threads take longer than one. The first probe (from the second call on)
  // switches, and from then on only probes run on two.
  const int64_t on_one = calls_on_one(g, 100000, 100, 160);
  EXPECT_EQ(g.preferred_threads(), 1);
  EXPECT_GT(on_one, 100000 - 100000 / 50);
  // The load goes away: the next probe, at most kMaxGap of one-thread calls away, finds two
  // threads faster again.
  const auto gap_calls = static_cast<int64_t>(Governor::kMaxGap / 100e-6);
  calls_on_one(g, gap_calls + 1000, 100, 55);
  EXPECT_EQ(g.preferred_threads(), 2);
}

TEST(AdaptiveThreads, NearTiesGoToOneThread) {
  // Two threads 2 % faster, or 2 % slower: not worth a second core.
  for (int many_us : {98, 102}) {
    Governor g;
    g.configure(2, true);
    calls_on_one(g, 5000, 100, many_us);
    EXPECT_EQ(g.preferred_threads(), 1) << many_us;
  }
  // 7 % faster: two threads stay preferred from the start...
  Governor g;
  g.configure(2, true);
  calls_on_one(g, 100000, 100, 93);
  EXPECT_EQ(g.preferred_threads(), 2);
}

TEST(AdaptiveThreads, ReturningToSeveralThreadsNeedsTheWiderMargin) {
  Governor g;
  g.configure(2, true);
  calls_on_one(g, 5000, 100, 160);
  ASSERT_EQ(g.preferred_threads(), 1);
  // ...but 7 % does not bring them back from one (10 % needed), so the choice does not flap
  // between the two margins; 12 % does, at the next probe.
  const auto gap_calls = static_cast<int64_t>(Governor::kMaxGap / 100e-6);
  calls_on_one(g, 3 * gap_calls, 100, 93);
  EXPECT_EQ(g.preferred_threads(), 1);
  calls_on_one(g, gap_calls + 1000, 100, 88);
  EXPECT_EQ(g.preferred_threads(), 2);
}

TEST(AdaptiveThreads, FixedOrSingleThreadCountsNeverChange) {
  Governor fixed;
  fixed.configure(2, false);
  EXPECT_EQ(calls_on_one(fixed, 1000, 100, 500), 0);
  Governor one;
  one.configure(1, true);
  EXPECT_EQ(calls_on_one(one, 1000, 500, 100), 1000);
  Governor bad;
  bad.configure(0, true);
  EXPECT_EQ(bad.max_threads(), 1);
}

}  // namespace
}  // namespace shoal
