#pragma once
// The curriculum experiment of "Incorporating Human Prior Knowledge to Reinforcement Learning
// Agent for Atari Games": an expert pre-trained on the 5 base concept maps of a
// category (a random map per episode, RPP / +SPR / +FM) and then fine-tuned on the target map,
// against a baseline trained on the target map from scratch. Steps to convergence = agent steps
// until the running success rate of the last `success_window` training episodes (sampled from
// the policy, i.e. non-greedy) first reaches 80%.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "learners/a3c/stats.h"

namespace shoal::a3c {

struct CurriculumOptions {
  nlohmann::json base = nlohmann::json::object();  // A3C config (network, workers, env keys)
  std::string category = "ladder";                 // "ladder" | "fire"
  bool rpp = true, spr = false, fm = false;        // pre-training randomization
  std::string target = "monster_kong/target.csv";
  int seeds = 5;
  std::uint64_t first_seed = 1;
  std::int64_t pretrain_steps = 200000;
  std::int64_t max_steps = 500000;  // cap of the target runs (censored there)
  std::int64_t eval_episodes = 200;
  double threshold = 0.8;
  std::string out_dir = "a3c_curriculum";
  bool progress = false;
};

struct TargetRun {
  std::uint64_t seed = 0;
  bool converged = false;
  std::int64_t steps = 0;  // steps to convergence, or max_steps when it did not converge
  double seconds = 0;
};

struct CurriculumResult {
  std::vector<TargetRun> baseline, expert;
  std::vector<double> pretrain_success;  // sampled-policy success on the pre-training maps
  Summary baseline_summary, expert_summary;
  WelchResult welch;  // baseline - expert
  nlohmann::json to_json() const;
};

// Runs every seed of both arms; writes <out_dir>/<arm>_seed<s>.jsonl training logs, heat maps
// (PNG) of the first seed's policies on the target map, and <out_dir>/summary.json.
CurriculumResult run_curriculum(const CurriculumOptions& options);

// The 5 base maps of a category (InvalidArgument for another name).
std::vector<std::string> concept_maps(const std::string& category);

}  // namespace shoal::a3c
