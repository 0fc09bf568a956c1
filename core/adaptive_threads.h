#pragma once
// Picks, call by call, whether a repeated parallel call (a batch step) runs on all of its
// threads or on one, from timings of the two taken back to back.
//
// Why: on a two-core machine with another busy process (a learner beside the envs, a CI
// runner, a laptop), a statically split batch waits for the thread that has half a core, and
// two threads lose to one; so do two threads on a small batch, where the fork and join cost
// more than the work. Which count is faster depends on the batch and on the load, which
// changes, so it is measured as the calls go. (Chunks that a free thread takes over from a
// busy one were tried first: with every core free they made two threads slower, 0.80 against
// 1.16 G fish steps/s at 16k envs, and a preempted thread still holds up the join.)
//
// How: most calls run on the preferred count without being timed. Now and then a probe times
// calls on the preferred count and then on the other, each side for at least kProbeSeconds
// (long enough to span the scheduler's time slices, so that a worker that is sometimes
// descheduled is judged by its average). Several threads have to earn the core they take: they
// stay preferred while at least kKeepMany (5 %) faster per call than one, and come back from one
// only when at least kRegainMany (10 %) faster. Near-ties thus go to one thread, which also
// spares the caller's own parallel loops (a policy writing its actions in the step's chunks) a
// fork and join that buy nothing, and the gap between the two margins keeps the choice from
// flapping. The gap to the next probe, in calls of the preferred count, starts at kFirstGap
// seconds and doubles up to kMaxGap while probes keep the choice; a switch starts it again. A
// steady load so costs at most kProbeSeconds of the slower count per kMaxGap, about 0.4 % of the
// time. (2 ms probes 10 ms apart, tried first, were fooled by lucky windows: under load they
// kept switching to two threads.)
// Results never depend on the choice: every parallel call in shoal is bit-identical for any
// thread count (core/parallel_for.h).

#include <algorithm>
#include <chrono>
#include <cstdint>

namespace shoal {

// Clock: a std::chrono clock (a test passes one it advances itself).
template <class Clock>
class BasicAdaptiveThreads {
 public:
  static constexpr double kProbeSeconds = 8e-3;
  static constexpr int kMinProbeCalls = 2;
  static constexpr double kFirstGap = 40e-3, kMaxGap = 2.0;
  // Per-call time of several threads over one thread's: to stay on several, and to return to them.
  static constexpr double kKeepMany = 0.95, kRegainMany = 0.90;

  // threads: the most threads a call may use. adaptive false: always exactly that many.
  void configure(int threads, bool adaptive) {
    *this = BasicAdaptiveThreads{};
    max_threads_ = threads < 1 ? 1 : threads;
    adaptive_ = adaptive && max_threads_ > 1;
    preferred_ = last_ = max_threads_;
  }

  // Runs call(threads) once with the count this call gets.
  template <class Call>
  void run(Call&& call) {
    ++calls_;
    if (!adaptive_ || (phase_ == Phase::kSteady && calls_ < next_probe_)) {
      const int threads = adaptive_ ? preferred_ : max_threads_;
      call(threads);
      count(threads);
      return;
    }
    if (phase_ == Phase::kSteady) phase_ = Phase::kPreferred;
    Side& side = phase_ == Phase::kPreferred ? preferred_side_ : other_side_;
    const int threads = phase_ == Phase::kPreferred ? preferred_ : other_count();
    const auto t0 = Clock::now();
    call(threads);
    side.seconds += std::chrono::duration<double>(Clock::now() - t0).count();
    ++side.calls;
    count(threads);
    if (side.calls < kMinProbeCalls || side.seconds < kProbeSeconds) return;
    if (phase_ == Phase::kPreferred) {
      phase_ = Phase::kOther;
      return;
    }
    finish_probe();
  }

  int max_threads() const { return max_threads_; }
  int preferred_threads() const { return preferred_; }
  // The count the last call ran on (work that follows a call on its outputs should use it).
  int last_threads() const { return last_; }
  // Calls so far, and how many of them ran on more than one thread.
  int64_t calls() const { return calls_; }
  int64_t calls_on_several_threads() const { return several_; }

 private:
  enum class Phase { kSteady, kPreferred, kOther };
  struct Side {
    double seconds = 0;
    int64_t calls = 0;
    double per_call() const { return seconds / static_cast<double>(calls); }
  };

  int other_count() const { return preferred_ == 1 ? max_threads_ : 1; }
  void count(int threads) {
    several_ += threads > 1;
    last_ = threads;
  }

  void finish_probe() {
    const double keep = preferred_side_.per_call(), other = other_side_.per_call();
    double per_call = keep;
    const bool on_many = preferred_ > 1;
    const double many = on_many ? keep : other, one = on_many ? other : keep;
    const bool switch_count = on_many ? !(many < kKeepMany * one) : many < kRegainMany * one;
    if (switch_count) {
      preferred_ = other_count();
      gap_ = kFirstGap;
      per_call = other;
    } else if (gap_ < kMaxGap) {
      gap_ = std::min(kMaxGap, 2 * gap_);
    }
    const double calls = per_call > 0 ? gap_ / per_call : 1e9;
    next_probe_ = calls_ + 1 + static_cast<int64_t>(std::min(calls, 1e12));
    phase_ = Phase::kSteady;
    preferred_side_ = other_side_ = Side{};
  }

  int max_threads_ = 1;
  bool adaptive_ = false;
  int preferred_ = 1, last_ = 1;
  Phase phase_ = Phase::kSteady;
  Side preferred_side_, other_side_;
  int64_t calls_ = 0, several_ = 0;
  int64_t next_probe_ = 2;  // the first call warms caches and pages up, untimed
  double gap_ = kFirstGap;
};

using AdaptiveThreads = BasicAdaptiveThreads<std::chrono::steady_clock>;

}  // namespace shoal
