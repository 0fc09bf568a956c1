#pragma once
// Fish maze step kernel: a table-driven grid walk.
//
// The maze is compiled once into one packed table entry per (cell, action), so one step of one
// env is a single table load plus a few column updates, with no branch: the loop over a block of
// envs vectorises into gathers. `FishMazeModel` is immutable during a run; `FishMazeState`
// holds the mutable SoA columns of a batch.

#include <cstdint>
#include <vector>

#include "core/aligned_buffer.h"
#include "core/rng.h"
#include "core/step_result.h"

namespace shoal {

inline constexpr int kFishNumActions = 4;  // N, E, S, W

// Packed transition: bits 0..29 next cell, bit 30 the move enters a dead-end arm, bit 31 the
// next cell is the goal.
inline constexpr uint32_t kFishCellMask = (1u << 30) - 1;
inline constexpr int kFishErrorBit = 30;
inline constexpr int kFishGoalBit = 31;

struct FishMazeModel {
  int32_t rows = 0, cols = 0;
  AlignedBuffer<uint32_t> transition;  // (cells x 4) packed next cell / error / goal
  float step_reward = -1.0f;           // reward of a move that does not reach the goal
  float goal_reward = 100.0f;          // reward of the move that reaches the goal
  std::vector<int32_t> start_cells;    // the start states, drawn uniformly at reset
};

// The state columns, each declared once and expanded into the state and the stepper.
#define SHOAL_FISH_FIELDS(X)                                   \
  X(int32_t, cell)   /* current cell index; the observation */ \
  X(int32_t, errors) /* dead-end entries in the current episode */

struct FishMazeState {
  explicit FishMazeState(int64_t n) {
#define SHOAL_FISH_SIZE(type, name) name = AlignedBuffer<type>(n);
    SHOAL_FISH_FIELDS(SHOAL_FISH_SIZE)
#undef SHOAL_FISH_SIZE
  }
#define SHOAL_FISH_COLUMN(type, name) AlignedBuffer<type> name;  // (N)
  SHOAL_FISH_FIELDS(SHOAL_FISH_COLUMN)
#undef SHOAL_FISH_COLUMN
};

// Puts env i on a start cell drawn from its generator (draw 0 at step 0 of the episode).
inline void fish_maze_reset(const FishMazeModel& model, FishMazeState& state, int64_t i,
                            CounterRng& rng) {
  const auto k = rng.uniform_int(static_cast<uint32_t>(model.start_cells.size()));
  state.cell[i] = model.start_cells[k];
}

inline void fish_maze_clear_stats(FishMazeState& state, int64_t i) { state.errors[i] = 0; }

// The step of a chunk of the batch. It holds raw column pointers, so that within a loop the
// compiler keeps them in registers (a store through one column cannot move another) and the
// loop over envs vectorises into one gather per block of envs.
class FishMazeStepper {
 public:
  FishMazeStepper(const FishMazeModel& model, FishMazeState& state)
      : transition_(model.transition.data()),
        step_reward_(model.step_reward),
        goal_reward_(model.goal_reward)
#define SHOAL_FISH_POINTER(type, name) , name##_(state.name.data())
            SHOAL_FISH_FIELDS(SHOAL_FISH_POINTER)
#undef SHOAL_FISH_POINTER
  {
  }

  // One move of env i. Precondition: 0 <= action < 4 (checked at the API boundary).
  StepResult step(int64_t i, int32_t action) const {
    const uint32_t t = transition_[cell_[i] * kFishNumActions + action];
    const bool goal = (t >> kFishGoalBit) != 0;
    cell_[i] = static_cast<int32_t>(t & kFishCellMask);
    errors_[i] += static_cast<int32_t>((t >> kFishErrorBit) & 1u);
    return {goal ? goal_reward_ : step_reward_, goal};
  }

 private:
  const uint32_t* transition_;
  float step_reward_, goal_reward_;
#define SHOAL_FISH_MEMBER(type, name) type* name##_;
  SHOAL_FISH_FIELDS(SHOAL_FISH_MEMBER)
#undef SHOAL_FISH_MEMBER
};

}  // namespace shoal
