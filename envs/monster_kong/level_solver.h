#pragma once
// Shortest winning action sequences of a Monster Kong layout: a breadth-first search over the
// real agent step (kong_agent_step, the kernel every env steps with), from the map's own start.
//
// A search node is the player's whole dynamic state (centre, speed, flags, monsters alive) after
// an agent step; two nodes with the same state have the same futures, so each is expanded once.
// Dying ends a branch; so does falling below the map (the reference never kills a faller, but
// nothing can happen there any more).

#include <cstddef>
#include <cstdint>
#include <vector>

#include "envs/monster_kong/kernel.h"

namespace shoal {

struct KongSolveLimits {
  int32_t max_steps = 400;          // longest solution searched (agent steps)
  std::size_t max_states = 400000;  // distinct states expanded before giving up
};

struct KongSolution {
  bool solved = false;
  std::vector<int32_t> actions;  // a shortest winning sequence (empty when not solved)
  std::size_t states = 0;        // distinct states seen
};

// The body a reset without randomization puts on the layout's own start.
KongBody kong_start_body(const KongLayout& l, const KongParams& p);

// Searches from kong_start_body(l, p). p.max_frames is ignored (limits.max_steps bounds the
// search instead).
KongSolution kong_solve(const KongLayout& l, const KongParams& p, const KongSolveLimits& limits);

}  // namespace shoal
