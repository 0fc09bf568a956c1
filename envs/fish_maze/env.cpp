#include "envs/fish_maze/env.h"

#include <algorithm>

#include "batch_envs/config.h"
#include "batch_envs/vector_env.h"
#include "core/error.h"
#include "io/text_file.h"

namespace shoal {
namespace {

constexpr const char* kId = "FishMaze-v0";

const nlohmann::json& defaults() {
  static const nlohmann::json d = {{"map", "fish_maze.txt"},
                                   {"step_reward", -1.0},
                                   {"goal_reward", 100.0},
                                   {"start_cells", nlohmann::json::array()}};
  return d;
}

// "start_cells": [] keeps every start state of the map; a list narrows the reset's draw to those
// cells, each of which must be one of the map's start states.
void narrow_start_cells(const MazeMap& map, const nlohmann::json& cells,
                        std::vector<int32_t>& start_cells) {
  if (!cells.is_array())
    throw ConfigError(std::string(kId) + ": config key 'start_cells' = " + cells.dump() +
                      ", expected a list of cell indices");
  if (cells.empty()) return;
  std::string starts;
  for (int32_t s : start_cells) starts += (starts.empty() ? "" : ", ") + std::to_string(s);
  std::vector<int32_t> chosen;
  for (const auto& c : cells) {
    const bool is_start = c.is_number_integer() && std::find(start_cells.begin(), start_cells.end(),
                                                             c.get<int64_t>()) != start_cells.end();
    if (!is_start)
      throw ConfigError(std::string(kId) + ": config key 'start_cells' = " + cells.dump() + ": " +
                        c.dump() + " is not a start state of " + map.source +
                        " (its start states are " + starts + ")");
    chosen.push_back(c.get<int32_t>());
  }
  start_cells = std::move(chosen);
}

}  // namespace

EnvSpec fish_maze_spec(const nlohmann::json& user_config) {
  EnvSpec spec = common_env_spec(kId, defaults(), 1000, user_config);
  // In the order of the map's transition table.
  set_discrete_actions(spec, {"north", "east", "south", "west"});
  // The cell range is known once the map is loaded; make_fish_maze fills it in.
  spec.observation = {"cell", DType::Int32, {}, 0, 0};
  spec.info_keys = {"errors"};
  // Per step: action (4 B read), cell and errors (4+4 B read and written), reward (4), flags
  // (1+1), episode return and length (4+4 read and written), pending byte (1 read).
  spec.bytes_per_step = 4 + 16 + 4 + 2 + 16 + 1;
  return spec;
}

FishMazeModel build_fish_maze_model(const MazeMap& map, float step_reward, float goal_reward) {
  const int32_t cells = map.num_cells();
  if (static_cast<uint32_t>(cells) > kFishCellMask)
    throw FileError(map.source + ": " + std::to_string(cells) + " cells, at most " +
                    std::to_string(kFishCellMask) + " supported");
  FishMazeModel model;
  model.rows = map.rows;
  model.cols = map.cols;
  model.step_reward = step_reward;
  model.goal_reward = goal_reward;
  model.transition = AlignedBuffer<uint32_t>(cells * kFishNumActions);

  // An error is a move from the main path into a dead-end entrance (docs/engine.md, "The fish maze
  // map format": crossing from a T-junction into its dead-end arm). Walking back out of an arm is
  // not one.
  const auto main_path = maze_main_path(map);
  for (int32_t c = 0; c < cells; ++c) {
    for (int a = 0; a < kFishNumActions; ++a) {
      const int32_t next = map.neighbour(c, a);
      const bool error = main_path[c] && next != c && map.cells[next] == MazeCell::DeadEnd;
      const bool goal = map.cells[next] == MazeCell::Goal;
      model.transition[c * kFishNumActions + a] = static_cast<uint32_t>(next) |
                                                  uint32_t{error} << kFishErrorBit |
                                                  uint32_t{goal} << kFishGoalBit;
    }
  }
  model.start_cells = map.cells_of(MazeCell::Start);
  return model;
}

std::unique_ptr<BatchEnv> make_fish_maze(const nlohmann::json& user_config, int64_t num_envs,
                                         AutoresetMode mode) {
  EnvSpec spec = fish_maze_spec(user_config);
  const MazeMap map = load_maze_map(find_map_file(config_string(kId, spec.config, "map")));
  spec.observation.high = map.num_cells() - 1;
  spec.grid_rows = map.rows;
  spec.grid_cols = map.cols;
  auto model = build_fish_maze_model(map, static_cast<float>(spec.config["step_reward"]),
                                     static_cast<float>(spec.config["goal_reward"]));
  narrow_start_cells(map, spec.config["start_cells"], model.start_cells);
  return std::make_unique<VectorEnv<FishMazeEnv>>(std::move(spec), num_envs, mode,
                                                  std::move(model));
}

}  // namespace shoal
