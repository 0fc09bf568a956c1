#include "batch_envs/fish_maze_reference.h"

#include "kernels/rng.h"

namespace shoal::testing {

FishMazeReference::FishMazeReference(const MazeMap& map, float step_reward, float goal_reward,
                                     int32_t max_episode_steps, AutoresetMode mode)
    : map_(map),
      main_path_(maze_main_path(map)),
      step_reward_(step_reward),
      goal_reward_(goal_reward),
      max_steps_(max_episode_steps),
      mode_(mode) {}

void FishMazeReference::start_episode() {
  // The start state is draw 0 of the env's stream at (episode, step 0).
  const auto starts = map_.cells_of(MazeCell::Start);
  CounterRng rng(seed_, episode_, 0);
  const int32_t start = starts[rng.uniform_int(static_cast<uint32_t>(starts.size()))];
  row_ = start / map_.cols;
  col_ = start % map_.cols;
  return_ = 0;
  length_ = 0;
  errors_ = 0;
}

FishOutput FishMazeReference::snapshot() const {
  FishOutput out;
  out.obs = row_ * map_.cols + col_;
  out.reward = reward_;
  out.terminated = terminated_;
  out.truncated = truncated_;
  out.episode_return = return_;
  out.episode_length = length_;
  out.errors = errors_;
  out.has_final_obs = has_final_;
  out.final_obs = final_obs_;
  return out;
}

FishOutput FishMazeReference::reset(uint64_t seed) {
  seed_ = seed;
  episode_ = 0;
  start_episode();
  reward_ = 0;
  terminated_ = truncated_ = ended_last_step_ = has_final_ = false;
  return snapshot();
}

FishOutput FishMazeReference::reset_next_episode() {
  ++episode_;
  start_episode();
  reward_ = 0;
  terminated_ = truncated_ = ended_last_step_ = has_final_ = false;
  return snapshot();
}

FishOutput FishMazeReference::step(int action) {
  has_final_ = false;
  if (ended_last_step_) {
    ended_last_step_ = false;
    if (mode_ == AutoresetMode::NextStep) {
      // The step after an end only resets; the action is ignored.
      ++episode_;
      start_episode();
      reward_ = 0;
      terminated_ = truncated_ = false;
      return snapshot();
    }
    // SameStep reset already happened; statistics restart now.
    return_ = 0;
    length_ = 0;
    errors_ = 0;
  }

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
  reward_ = at_goal ? goal_reward_ : step_reward_;
  return_ += reward_;
  ++length_;
  terminated_ = at_goal;
  truncated_ = length_ >= max_steps_;

  if (terminated_ || truncated_) {
    ended_last_step_ = true;
    if (mode_ == AutoresetMode::SameStep) {
      has_final_ = true;
      final_obs_ = to;
      // Reset the position now; the statistics of the ended episode stay visible this step.
      const float ret = return_;
      const int32_t len = length_, errs = errors_;
      ++episode_;
      start_episode();
      return_ = ret;
      length_ = len;
      errors_ = errs;
    }
  }
  return snapshot();
}

}  // namespace shoal::testing
