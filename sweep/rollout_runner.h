#pragma once
// Run kind "rollout": a batch of a registered env stepped by a seeded uniform random policy.
//
// Parameters (defaults): env "FishMaze-v0", num_envs 256, steps 1000 (batch steps), config {}
// (the env's config overrides). Metrics: episodes (ended within the steps), mean_return and
// mean_length over them, env_steps. Timing: steps_per_s (env steps per second).

#include "sweep/runner.h"

namespace shoal::sweep {

RunnerKind rollout_runner();

}  // namespace shoal::sweep
