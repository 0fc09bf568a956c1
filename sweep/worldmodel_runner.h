#pragma once
// Run kind "worldmodel": train the thesis' world model (learners/world_model/) for a fixed number
// of subsequences, then evaluate it on the images it did not train on: BFS-planner success over
// `eval_games` games and NMI per simulated step. A pure function of (parameters, seed): training
// stops at a sample budget, never at a time budget, and is bit-identical for any thread count.
//
// Parameters (defaults): game "complex" ("linear", "linear4" or "complex"), h_max 4, samples
// 1,000,000, batch 16, lr 1e-4, split "auto", data_dir "", eval_games 500, depth 5,
// nmi_sequences 3200 (0: no NMI), nmi_steps 20, kmeans_restarts 100, kmeans_iterations 300,
// learner {} (any other key of the learner config, docs/world_model.md).
// Metrics: game, h_max, split, train_images, eval_images, samples, games, successes, success,
// mean_plan_length, by_distance ([distance, games, successes] by the start's shortest distance to
// the goal; 0 = unreachable), nmi (per step). Timing: train_seconds, eval_seconds, samples_per_s.
// After a sweep it writes success.csv, success.svg, nmi.csv and nmi.svg into the output folder.

#include "sweep/runner.h"

namespace shoal::sweep {

RunnerKind worldmodel_runner();

// The seed of a run's NMI draw (its start images and action sequences) from the run's seed. The
// planner games and k-means take the run's seed itself. `shoal worldmodel eval --seed S` uses the
// same by default, so that it reproduces a record's NMI as well as its success.
std::uint64_t worldmodel_nmi_seed(std::uint64_t run_seed);

}  // namespace shoal::sweep
