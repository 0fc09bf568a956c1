#include "envs/mnist_game/mnist_game_reference.h"

#include "core/rng.h"

namespace shoal::testing {

MnistGameReference::MnistGameReference(const MnistSet& set, std::vector<std::string> ops,
                                       std::vector<int32_t> targets, int32_t max_episode_steps,
                                       AutoresetMode mode)
    : images_of_(10),
      ops_(std::move(ops)),
      targets_(std::move(targets)),
      episodes_(max_episode_steps, mode) {
  for (int32_t k = 0; k < static_cast<int32_t>(set.labels.size()); ++k)
    images_of_[set.labels[k]].push_back(k);
}

int32_t MnistGameReference::random_image(int32_t digit, CounterRng& rng) const {
  const auto& ids = images_of_[digit];
  return ids[rng.uniform_int(static_cast<uint32_t>(ids.size()))];
}

void MnistGameReference::start_episode(CounterRng& rng) {
  // Draws 0-3 at (episode, step 0): goal, start (one of the 9 other digits), start image, goal
  // image.
  goal_ = targets_[rng.uniform_int(static_cast<uint32_t>(targets_.size()))];
  std::vector<int32_t> others;
  for (int32_t d = 1; d <= 9; ++d) others.push_back((goal_ + d) % 10);
  digit_ = others[rng.uniform_int(9)];
  image_ = random_image(digit_, rng);
  goal_image_ = random_image(goal_, rng);
}

MnistOutput MnistGameReference::snapshot() const {
  MnistOutput out;
  out.digit = digit_;
  out.image = image_;
  out.goal = goal_;
  out.goal_image = goal_image_;
  out.reward = episodes_.reward();
  out.terminated = episodes_.terminated();
  out.truncated = episodes_.truncated();
  out.episode_return = episodes_.episode_return();
  out.episode_length = episodes_.episode_length();
  out.has_final_obs = episodes_.has_final();
  out.final_image = final_image_;
  return out;
}

MnistOutput MnistGameReference::reset(uint64_t seed) {
  episodes_.reset(*this, seed);
  return snapshot();
}

MnistOutput MnistGameReference::reset_next_episode() {
  episodes_.reset_next_episode(*this);
  return snapshot();
}

MnistOutput MnistGameReference::step(int action) {
  episodes_.step(*this, action);
  return snapshot();
}

Move MnistGameReference::move(int action, CounterRng& rng) {
  // The op, mod 10.
  const std::string& op = ops_[action];
  const int k = op[1] - '0';
  if (op[0] == '+') digit_ = (digit_ + k) % 10;
  if (op[0] == '-') digit_ = ((digit_ - k) % 10 + 10) % 10;
  if (op[0] == '*') digit_ = digit_ * k % 10;
  // A fresh image of the new digit: draw 0 at this step's counter.
  image_ = random_image(digit_, rng);
  const bool hit = digit_ == goal_;
  return {hit ? 1.0f : 0.0f, hit};
}

}  // namespace shoal::testing
