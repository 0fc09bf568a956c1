#pragma once
// Fish maze step kernel: a table-driven grid walk.
//
// The maze is compiled once into per-(cell, action) tables, so one step of one env is three table
// loads and a few stores. `FishMazeModel` is immutable during a run; `FishMazeState` holds the
// mutable SoA columns of a batch.

#include <cstdint>
#include <vector>

#include "kernels/aligned_buffer.h"
#include "kernels/rng.h"
#include "kernels/step_result.h"

namespace shoal {

inline constexpr int kFishNumActions = 4;  // N, E, S, W

struct FishMazeModel {
  int32_t rows = 0, cols = 0;
  AlignedBuffer<int32_t> next_cell;   // (cells x 4) cell reached by each action
  AlignedBuffer<float> reward;        // (cells x 4) reward of each action
  AlignedBuffer<int32_t> error;       // (cells x 4) 1 when the move enters a dead-end arm
  AlignedBuffer<uint8_t> is_goal;     // (cells)
  std::vector<int32_t> start_cells;   // the start states, drawn uniformly at reset
};

struct FishMazeState {
  explicit FishMazeState(int64_t n) : cell(n), errors(n) {}
  AlignedBuffer<int32_t> cell;    // (N) current cell index; also the observation
  AlignedBuffer<int32_t> errors;  // (N) dead-end entries in the current episode
};

// Puts env i on a start cell drawn from its generator. Episode statistics are cleared apart.
inline void fish_maze_reset(const FishMazeModel& model, FishMazeState& state, int64_t i,
                            CounterRng& rng) {
  const auto k = rng.uniform_int(static_cast<uint32_t>(model.start_cells.size()));
  state.cell[i] = model.start_cells[k];
}

inline void fish_maze_clear_stats(FishMazeState& state, int64_t i) { state.errors[i] = 0; }

// One move of env i. Precondition: 0 <= action < 4 (checked at the API boundary).
inline StepResult fish_maze_step(const FishMazeModel& model, FishMazeState& state, int64_t i,
                                 int32_t action) {
  const int32_t k = state.cell[i] * kFishNumActions + action;
  const int32_t next = model.next_cell[k];
  state.cell[i] = next;
  state.errors[i] += model.error[k];
  return {model.reward[k], model.is_goal[next] != 0};
}

}  // namespace shoal
