#pragma once
// "FishMaze-v0": the guppy T-maze of the report "Can Machines Learn like Fish" (after
// Lucon-Xiccato & Bisazza 2017, "Complex maze learning by fish") as a batch env; docs/engine.md's
// "The fish maze map format" describes the map.
//
// Observation: the cell index (int32, scalar per env). Actions: 0 N, 1 E, 2 S, 3 W; a move into a
// wall leaves the fish in place. Reward: step_reward per move, goal_reward on the move that
// reaches the goal (which ends the episode). Info "errors": entries into a dead-end arm from the
// main path in the current episode.

#include <memory>
#include <nlohmann/json.hpp>

#include "batch_envs/batch_env.h"
#include "envs/fish_maze/kernel.h"
#include "envs/fish_maze/map_file.h"

namespace shoal {

struct FishMazeEnv {
  using Model = FishMazeModel;
  using State = FishMazeState;

  static void reset(const Model& m, State& s, int64_t i, CounterRng& rng) {
    fish_maze_reset(m, s, i, rng);
  }
  static void clear_stats(State& s, int64_t i) { fish_maze_clear_stats(s, i); }
  struct Stepper {
    Stepper(const Model& m, State& s) : kernel(m, s) {}
    StepResult step(int64_t i, int32_t a, CounterRng&) const { return kernel.step(i, a); }
    FishMazeStepper kernel;
  };
  static const std::byte* observation(const State& s) {
    return reinterpret_cast<const std::byte*>(s.cell.data());
  }
  static const int32_t* info(const State& s, std::size_t) { return s.errors.data(); }
  template <class F>
  static void columns(State& s, F&& f) {
#define SHOAL_FISH_VISIT(type, name) f(#name, s.name);
    SHOAL_FISH_FIELDS(SHOAL_FISH_VISIT)
#undef SHOAL_FISH_VISIT
  }
};

// Default config: {"map": "fish_maze.txt", "step_reward": -1, "goal_reward": 100,
// "start_cells": [], "max_episode_steps": 1000}. "map" is a path or the name of a shipped map;
// "start_cells" narrows the reset's uniform draw to some of the map's start states ([]: all).
EnvSpec fish_maze_spec(const nlohmann::json& user_config);

// Compiles a map into the per-(cell, action) tables of the step kernel.
FishMazeModel build_fish_maze_model(const MazeMap& map, float step_reward, float goal_reward);

std::unique_ptr<BatchEnv> make_fish_maze(const nlohmann::json& user_config, int64_t num_envs,
                                         AutoresetMode mode);

}  // namespace shoal
