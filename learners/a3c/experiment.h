#pragma once
// The runs of the curriculum experiment of "Incorporating Human Prior Knowledge to Reinforcement
// Learning Agent for Atari Games": pre-training an expert on the 5 base concept maps of a
// category (a random map per episode, RPP / +SPR / +FM), and fine-tuning on the target map from
// an expert's parameters or, for the baseline, from scratch. Steps to convergence = agent steps
// until the running success rate of the last `success_window` training episodes (sampled from
// the policy, i.e. non-greedy) first reaches the threshold (80%).
//
// A run trains in chunks of cap / curve_points steps: after each it samples the learning curve
// (steps, running success) and, every `checkpoint_every` steps, writes a resume checkpoint
// (Trainer::save: parameters, optimizers, envs' episodes, success window) with the curve so far.
// A run started again with the same resume path continues from it; with one worker the
// result is bit-identical to an uninterrupted run. The sweep kinds `a3c_pretrain` and
// `a3c_finetune` (sweep/a3c_runner.h) and `shoal a3c curriculum` are built on these.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "learners/a3c/a3c_config.h"

namespace shoal::a3c {

struct RunSpec {
  nlohmann::json config;       // the A3C config (presets expanded, env maps and seed set)
  std::int64_t max_steps = 0;  // the step cap
  bool stop_at_threshold = true;
  double threshold = 0.8;
  std::int64_t curve_points = 100;    // curve samples over the cap (at least 1)
  std::int64_t checkpoint_every = 0;  // steps between resume checkpoints; 0: none
  std::string resume_path;  // resume checkpoint ("" = none); removed when the run finishes
  // With a resume path: the run ends by writing a checkpoint of its final state instead of
  // removing it, and the caller removes it with finish_run once it has used the result. A run
  // killed in what the caller does next (a sweep's evaluation, minutes) then starts again at
  // its end; without it the file is gone by then and the run trains again from scratch.
  bool keep_final_checkpoint = false;
  std::string log_path;      // JSONL training log, appended ("" = none)
  std::string init_params;   // a parameter checkpoint to start from ("" = from scratch)
  std::string final_params;  // where to write the final parameters ("" = nowhere)
  bool progress = false;
  // Optional: a score of the parameters (e.g. success on held-out levels) taken every
  // `probe_every` steps, at the first curve sample past each multiple.
  std::function<double(std::span<const float>)> probe;
  std::int64_t probe_every = 0;
  // > 0: stop once a probe reaches it (RunResult::probe_converged_at).
  double probe_stop = 0;
  // Optional model selection: at every probe the parameters are also scored by `select` (e.g.
  // success on a validation range disjoint from the training and the test levels), and the
  // best-scoring ones (the earliest of equals) are kept as RunResult::selected_params. A resume
  // checkpoint keeps them beside it (resume_path + ".selected-<step>"), so a resumed run selects
  // the same parameters. `selected_params_path` ("" = nowhere) is where they are written at the
  // end.
  std::function<double(std::span<const float>)> select;
  std::string selected_params_path;
};

struct RunResult {
  std::int64_t steps = 0, episodes = 0, updates = 0;
  std::int64_t converged_at = -1;  // -1: not within the cap (censored at max_steps)
  double final_success = 0;        // running success at the end
  std::vector<std::int64_t> curve_steps;
  std::vector<double> curve_success;
  std::vector<std::int64_t> probe_steps;  // where the probe ran, and what it gave
  std::vector<double> probe_values;
  std::int64_t probe_converged_at = -1;  // first probe at or above probe_stop; -1: none
  bool resumed = false;                  // continued from a resume checkpoint
  double seconds = 0, steps_per_s = 0;
  std::vector<float> params;
  // With RunSpec::select: its score at every probe, and the parameters that scored best.
  std::vector<double> select_values;  // one per probe_steps entry
  std::int64_t selected_at = -1;      // the probe step of selected_params; -1: no selection
  double selected_value = 0;
  std::vector<float> selected_params;
};

// Trains one run as described above. FileError for unreadable checkpoints or logs.
RunResult train_run(const RunSpec& spec);

// Removes the final checkpoint that train_run kept (RunSpec::keep_final_checkpoint) and the
// selected parameters beside it; nothing when there is none.
void finish_run(const RunSpec& spec, const RunResult& r);

// A parameter checkpoint (format "shoal-a3c-params": the config and the parameters only).
void save_params(const std::string& path, const A3cConfig& cfg, std::span<const float> params);
// The parameters of a "shoal-a3c-params" or "shoal-a3c" checkpoint for a model of cfg;
// FileError naming the file and the mismatching tensor for another network.
std::vector<float> load_params(const std::string& path, const A3cConfig& cfg);

// The 5 base maps of a category (InvalidArgument for another name).
std::vector<std::string> concept_maps(const std::string& category);

// The A3C config of a run: `preset` (','-joined names) under `config`, with the env's maps, the
// randomization switches and the seed set.
nlohmann::json run_config(const std::string& preset, const nlohmann::json& config,
                          const std::vector<std::string>& maps, bool rpp, bool spr, bool fm,
                          std::uint64_t seed);

}  // namespace shoal::a3c
