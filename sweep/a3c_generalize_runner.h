#pragma once
// Run kind "a3c_generalize": the generalization experiment of docs/generalization.md as sweep
// runs. One run trains A3C + ICM for a fixed budget of `steps` agent steps on `train_count`
// generated levels of `family` (ids train_start.., a Procgen training set), probing success on
// the test levels every `probe_every` steps, then scores the final policy on the protocol's sets
// (learners/a3c/generalization.h) at action repeats 4 and 1. Per-level successes go to
// <out>/per_level/<run id>.csv beside the records (small, committed with them); checkpoints to
// <out>/artifacts/<run id>/ as for the other A3C kinds.

#include "sweep/runner.h"

namespace shoal::sweep {

RunnerKind a3c_generalize_runner();

}  // namespace shoal::sweep
