#pragma once
// Run kind "nexting": the fish maze experiment of "Can Machines Learn like Fish"
// (learners/nexting/fish_experiment.h), every learner from every start state, `repeats` fish each.
//
// Parameters (defaults): repeats 2, trials 5, combine "mean", lookahead "step", init_noise 0,
// methods [] (all of seed_fish_methods(); or a list of their names), env_config {}.
// Metrics, per learner name: errors_per_trial (mean dead-end entries per trial over the fish),
// mean_errors (over trials), final_errors (last trial), final_length, final_reached_goal.

#include "sweep/runner.h"

namespace shoal::sweep {

RunnerKind nexting_runner();

}  // namespace shoal::sweep
