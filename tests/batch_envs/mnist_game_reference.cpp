#include "batch_envs/mnist_game_reference.h"

#include "kernels/rng.h"

namespace shoal::testing {

MnistGameReference::MnistGameReference(const MnistSet& set, std::vector<std::string> ops,
                                       std::vector<int32_t> targets, int32_t max_episode_steps,
                                       AutoresetMode mode)
    : images_of_(10),
      ops_(std::move(ops)),
      targets_(std::move(targets)),
      max_steps_(max_episode_steps),
      mode_(mode) {
  for (int32_t k = 0; k < static_cast<int32_t>(set.labels.size()); ++k)
    images_of_[set.labels[k]].push_back(k);
}

int32_t MnistGameReference::random_image(int32_t digit, CounterRng& rng) const {
  const auto& ids = images_of_[digit];
  return ids[rng.uniform_int(static_cast<uint32_t>(ids.size()))];
}

void MnistGameReference::start_episode() {
  // Draws 0-3 at (episode, step 0): goal, start (one of the 9 other digits), start image, goal
  // image.
  CounterRng rng(seed_, episode_, 0);
  goal_ = targets_[rng.uniform_int(static_cast<uint32_t>(targets_.size()))];
  std::vector<int32_t> others;
  for (int32_t d = 1; d <= 9; ++d) others.push_back((goal_ + d) % 10);
  digit_ = others[rng.uniform_int(9)];
  image_ = random_image(digit_, rng);
  goal_image_ = random_image(goal_, rng);
  return_ = 0;
  length_ = 0;
}

MnistOutput MnistGameReference::snapshot() const {
  MnistOutput out;
  out.digit = digit_;
  out.image = image_;
  out.goal = goal_;
  out.goal_image = goal_image_;
  out.reward = reward_;
  out.terminated = terminated_;
  out.truncated = truncated_;
  out.episode_return = return_;
  out.episode_length = length_;
  out.has_final_obs = has_final_;
  out.final_image = final_image_;
  return out;
}

MnistOutput MnistGameReference::reset(uint64_t seed) {
  seed_ = seed;
  episode_ = 0;
  start_episode();
  reward_ = 0;
  terminated_ = truncated_ = ended_last_step_ = has_final_ = false;
  return snapshot();
}

MnistOutput MnistGameReference::reset_next_episode() {
  ++episode_;
  start_episode();
  reward_ = 0;
  terminated_ = truncated_ = ended_last_step_ = has_final_ = false;
  return snapshot();
}

MnistOutput MnistGameReference::step(int action) {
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
    // SameStep: the reset happened already; statistics restart now.
    return_ = 0;
    length_ = 0;
  }

  // The op, mod 10.
  const std::string& op = ops_[action];
  const int k = op[1] - '0';
  if (op[0] == '+') digit_ = (digit_ + k) % 10;
  if (op[0] == '-') digit_ = ((digit_ - k) % 10 + 10) % 10;
  if (op[0] == '*') digit_ = digit_ * k % 10;

  // A fresh image of the new digit: draw 0 at this step's counter.
  ++length_;
  CounterRng rng(seed_, episode_, static_cast<uint32_t>(length_));
  image_ = random_image(digit_, rng);

  terminated_ = digit_ == goal_;
  reward_ = terminated_ ? 1.0f : 0.0f;
  return_ += reward_;
  truncated_ = length_ >= max_steps_;

  if (terminated_ || truncated_) {
    ended_last_step_ = true;
    if (mode_ == AutoresetMode::SameStep) {
      has_final_ = true;
      final_image_ = image_;
      // New episode now; the ended episode's statistics stay visible this step.
      const float ret = return_;
      const int32_t len = length_;
      ++episode_;
      start_episode();
      return_ = ret;
      length_ = len;
    }
  }
  return snapshot();
}

}  // namespace shoal::testing
