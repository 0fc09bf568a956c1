// A fixed amount of MonsterKong-v0 work for instruction counting: steps a batch of 4096 envs
// (target map, random actions as in `shoal bench`, NextStep autoreset, one thread) and marks
// the measured steps with callgrind's start/stop requests, so that
//   valgrind --tool=callgrind --instr-atstart=no kong_step_count OBS REPEAT STEPS
// reports the instructions of exactly STEPS x 4096 agent steps. Prints a hash of the final
// observations and rewards, so that two builds can be checked to compute the same thing.
// Valgrind 3.19 does not decode AVX-512, so build it for AVX2 (see docs/monster_kong.md).
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "bench/throughput.h"
#include "envs/monster_kong/env.h"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s grid|pixels|rgb ACTION_REPEAT STEPS\n", argv[0]);
    return 2;
  }
  const int64_t n = 4096;
  const int steps = std::atoi(argv[3]);
  auto env = shoal::make_monster_kong({{"obs", argv[1]}, {"action_repeat", std::atoi(argv[2])}}, n,
                                      shoal::AutoresetMode::NextStep);
  env->reset(uint64_t{1});
  std::vector<std::vector<int32_t>> actions(steps, std::vector<int32_t>(n));
  for (int t = 0; t < steps; ++t)
    for (int64_t i = 0; i < n; ++i)
      actions[t][i] = shoal::bench_action(i, static_cast<uint32_t>(t), 6);
  // A few unmeasured steps first, so that the measured ones are not the first of an episode.
  for (int t = 0; t < 5 && t < steps; ++t) env->step(actions[t]);
  CALLGRIND_START_INSTRUMENTATION;
  for (int t = 0; t < steps; ++t) env->step(actions[t]);
  CALLGRIND_STOP_INSTRUMENTATION;
  uint64_t h = 0;
  for (auto b : env->observation_bytes()) h = h * 131 + static_cast<uint8_t>(b);
  for (float r : env->reward()) h = h * 7 + static_cast<uint64_t>(r * 10);
  std::printf("hash %llx\n", static_cast<unsigned long long>(h));
  return 0;
}
