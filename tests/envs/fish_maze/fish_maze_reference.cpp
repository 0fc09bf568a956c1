#include "envs/fish_maze/fish_maze_reference.h"

#include "core/rng.h"

namespace shoal::testing {

FishMazeReference::FishMazeReference(const MazeMap& map, float step_reward, float goal_reward,
                                     int32_t max_episode_steps, AutoresetMode mode)
    : map_(map),
      main_path_(maze_main_path(map)),
      step_reward_(step_reward),
      goal_reward_(goal_reward),
      episodes_(max_episode_steps, mode) {}

void FishMazeReference::start_episode(CounterRng& rng) {
  // The start state is draw 0 of the env's stream at (episode, step 0).
  const auto starts = map_.cells_of(MazeCell::Start);
  const int32_t start = starts[rng.uniform_int(static_cast<uint32_t>(starts.size()))];
  row_ = start / map_.cols;
  col_ = start % map_.cols;
}

FishOutput FishMazeReference::snapshot() const {
  FishOutput out;
  out.obs = row_ * map_.cols + col_;
  out.reward = episodes_.reward();
  out.terminated = episodes_.terminated();
  out.truncated = episodes_.truncated();
  out.episode_return = episodes_.episode_return();
  out.episode_length = episodes_.episode_length();
  out.errors = errors_;
  out.has_final_obs = episodes_.has_final();
  out.final_obs = final_obs_;
  return out;
}

FishOutput FishMazeReference::reset(uint64_t seed) {
  episodes_.reset(*this, seed);
  return snapshot();
}

FishOutput FishMazeReference::reset_next_episode() {
  episodes_.reset_next_episode(*this);
  return snapshot();
}

FishOutput FishMazeReference::step(int action) {
  episodes_.step(*this, action);
  return snapshot();
}

Move FishMazeReference::move(int action, CounterRng&) {
  // Move unless a wall or the edge is in the way.
  static const int dr[4] = {-1, 0, 1, 0}, dc[4] = {0, 1, 0, -1};
  const int32_t from = row_ * map_.cols + col_;
  const int r = row_ + dr[action], c = col_ + dc[action];
  const bool inside = r >= 0 && r < map_.rows && c >= 0 && c < map_.cols;
  if (inside && map_.at(r, c) != MazeCell::Wall) {
    row_ = r;
    col_ = c;
  }
  const int32_t to = row_ * map_.cols + col_;

  // Wrong turn: from the main path into a dead-end entrance.
  if (to != from && main_path_[from] && map_.cells[to] == MazeCell::DeadEnd) ++errors_;

  const bool at_goal = map_.cells[to] == MazeCell::Goal;
  return {at_goal ? goal_reward_ : step_reward_, at_goal};
}

}  // namespace shoal::testing
