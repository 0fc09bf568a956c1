#pragma once
// The benchmark policy: a uniform random action for env i at step `tick`, as a hash of the two.
// It sits below its users: `shoal bench` and the perf gate drive envs with it, and the Python
// binding's reference_rollout replays it (tests/python reproduces it in numpy).

#include <cstdint>

namespace shoal {

// Branch-free 32-bit arithmetic, so a loop over envs vectorises and costs well under a
// nanosecond per action, leaving the env step dominant.
inline int32_t bench_action(int64_t i, uint32_t tick, uint32_t num_actions) {
  uint32_t x = static_cast<uint32_t>(i) * 0x9E3779B9u ^ tick * 0x85EBCA6Bu;
  x ^= x >> 16;
  x *= 0x7FEB352Du;
  x ^= x >> 15;
  x *= 0x846CA68Bu;
  x ^= x >> 16;
  return static_cast<int32_t>(((x >> 16) * num_actions) >> 16);
}

}  // namespace shoal
