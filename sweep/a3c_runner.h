#pragma once
// Run kinds "a3c_pretrain" and "a3c_finetune": the curriculum experiment of "Incorporating
// Human Prior Knowledge to Reinforcement Learning Agent for Atari Games" as sweep runs
// (learners/a3c/experiment.h, docs/a3c.md "Curriculum experiment as sweeps").
//
// a3c_pretrain trains an expert on a category's 5 concept maps (or `maps`) with RPP / +SPR /
// +FM for `steps` agent steps and writes its parameters as an artifact,
// <out>/artifacts/<run id>/final.ckpt. a3c_finetune trains on `target` until the running success
// reaches `threshold` or `steps` (the cap: censored there), from scratch (`expert` {}, the
// baseline) or from an expert named by its pre-training sweep's folder, parameters and seed:
// {"store": folder, "params": {...}, "seed": n}. The expert's run id is computed from those
// (sweep/grid.h run_id), so a fine-tuning sweep on another machine finds the expert in a copy of
// that folder, or fails that run with a FileError naming the missing record or checkpoint.
//
// Long runs write a resume checkpoint every `checkpoint_every` steps into
// <out>/artifacts/<run id>/resume.ckpt; a killed sweep's rerun continues the run from it (envs'
// episodes and the success window included). Per-run JSONL logs go to <out>/logs/<run id>.jsonl.
// Neither kind is deterministic in general (Hogwild workers): a record says whether its run was
// (one worker, and an expert that was too).

#include "sweep/runner.h"

namespace shoal::sweep {

// Shared by the A3C run kinds (and a3c_generalize_runner.h): the A3C config's seed is a
// non-negative int64, and evaluation episodes start at this seed, apart from every training
// env's seed.
inline constexpr std::uint64_t kA3cSeedMask = 0x7FFF'FFFF'FFFF'FFFFull;
inline constexpr std::uint64_t kA3cEvalSeed = 3'000'000'000ull;

RunnerKind a3c_pretrain_runner();
RunnerKind a3c_finetune_runner();

// The run id of the a3c_pretrain run that the a3c_finetune run with `params` (as written in its
// sweep) and `seed` starts from: expert.params, with this run's preset where they name none,
// and expert.seed or the run's own seed. "" for the baseline (expert {}).
std::string a3c_expert_run_id(const nlohmann::json& params, std::uint64_t seed);

}  // namespace shoal::sweep
