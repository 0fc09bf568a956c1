#pragma once
// Evaluation of a trained policy: success rate of the sampled (non-greedy) policy, as the
// curriculum paper evaluated, and its Fig. 7 action-probability heat maps (the player placed at
// every free cell).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

#include "learners/a3c/a3c_config.h"
#include "learners/a3c/model.h"

namespace shoal::a3c {

struct EvalResult {
  std::int64_t episodes = 0, successes = 0;
  double success_rate() const { return episodes ? static_cast<double>(successes) / episodes : 0; }
  double mean_length = 0;
};

// The env config evaluation runs: cfg.env with the evaluation protocol's action repeat and
// episode cap (cfg.eval_action_repeat, cfg.eval_max_episode_steps; 0 keeps the training value).
nlohmann::json eval_env_config(const A3cConfig& cfg);

// Runs `episodes` envs of eval_env_config(cfg) (one episode each, seeds seed..seed+episodes-1)
// with actions sampled from the policy of `params` (the seed evaluated the sampled policy, with
// action repeat 1); a success is an episode terminated with a positive reward.
EvalResult evaluate_policy(const A3cConfig& cfg, std::span<const float> params,
                           std::int64_t episodes, std::uint64_t seed);

// One evaluation episode: the level id it played (info "level"; the map index for a map set;
// 0 for other envs), whether it was a success, its length in agent steps, whether the time limit
// ended it (truncated and not terminated), and the env's info "cause" of its end where the env
// has that key (Monster Kong: 1 win, 2 fire, 3 monster, 0 the time limit; -1 for other envs).
struct EpisodeOutcome {
  std::int32_t group = 0;
  bool success = false;
  std::int64_t length = 0;
  bool timed_out = false;
  std::int32_t cause = -1;
};

// How a set of episodes ended: won, burnt by fire, caught by a monster (Monster Kong's info
// "cause"), lost otherwise (a terminated episode of an env without that key), or cut by the
// time limit. The five add up to the episodes.
struct EpisodeEnds {
  std::int64_t won = 0, fire = 0, monster = 0, lost = 0, time_limit = 0;
};
EpisodeEnds count_ends(std::span<const EpisodeOutcome> outcomes);

// evaluate_policy's episodes on any env config of cfg.env_id (e.g. a level range or a map that
// the policy was not trained on), one outcome per episode in env order.
std::vector<EpisodeOutcome> evaluate_episodes(const A3cConfig& cfg, std::span<const float> params,
                                              const nlohmann::json& env_config,
                                              std::int64_t episodes, std::uint64_t seed);

// Action probabilities with the agent placed in every cell of the grid it can stand on, at the
// start of an episode of cfg.env (seed 0; BatchEnv::probe_cells): probs[cell * actions + a],
// -1 where it cannot stand. Needs a grid env (InvalidArgument otherwise).
struct HeatMap {
  std::int64_t rows = 0, cols = 0;
  std::vector<std::string> action_names;
  std::vector<std::uint8_t> tile_rgb;  // (cells x 3) the env's tile colours
  std::vector<float> probs;
};
HeatMap action_heat_map(const A3cConfig& cfg, std::span<const float> params);

// Writes the heat map as a PNG: one panel per action side by side, each headed by the action's
// name, each cell drawn 12 px; cells the agent can stand on from black (p = 0) through red and
// yellow to white (p = 1), the others in their tile colour; a colour scale on the right.
void write_heat_map_png(const std::string& path, const HeatMap& map);

}  // namespace shoal::a3c
