#include "learners/world_model/games.h"

#include <algorithm>

#include "core/error.h"
#include "envs/mnist_game/env.h"

namespace shoal::wm {

GameSource::GameSource(const std::string& ops, std::shared_ptr<const MnistImagePool> pool,
                       std::int64_t max_steps, int threads)
    : ops_(ops), max_steps_(max_steps), threads_(threads), pool_(std::move(pool)) {
  const auto parsed = parse_mnist_ops(ops);
  num_actions_ = static_cast<std::int32_t>(parsed.size());
  next_.resize(kMnistDigits * num_actions_);
  for (std::int32_t d = 0; d < kMnistDigits; ++d)
    for (std::int32_t a = 0; a < num_actions_; ++a)
      next_[d * num_actions_ + a] = parsed[a].apply(d);
}

GameSource::GameSource(const std::string& ops, const std::string& data_dir, std::int64_t max_steps,
                       int threads)
    : GameSource(ops, load_mnist_pool(data_dir, "train"), max_steps, threads) {}

std::unique_ptr<BatchEnv> GameSource::make_batch(std::int64_t count,
                                                 std::uint64_t first_seed) const {
  // The env draws its images from this source's pool, not from files.
  const nlohmann::json config = {
      {"ops", ops_}, {"obs", "index"}, {"max_episode_steps", max_steps_}};
  auto env = make_mnist_game_on_pool(config, count, AutoresetMode::NextStep, pool_);
  env->set_parallel({threads_, 0});
  env->reset(first_seed);
  return env;
}

std::vector<Game> GameSource::random_games(std::int64_t count, std::uint64_t first_seed) {
  std::vector<Game> games(count);
  if (count == 0) return games;
  auto env = make_batch(count, first_seed);
  const auto obs = env->observation<std::int32_t>();
  const auto digit = env->info("digit");
  const auto goal = env->output<std::int32_t>("goal");
  const auto goal_digit = env->info("goal_digit");
  for (std::int64_t i = 0; i < count; ++i) {
    games[i].images.push_back(obs[i]);
    games[i].digits.push_back(digit[i]);
    games[i].goal_image = goal[i];
    games[i].goal_digit = goal_digit[i];
  }
  // Step the whole batch until every env has finished its first episode; rows that are done
  // keep being stepped (the engine needs an action for each) but are no longer recorded.
  std::vector<std::uint8_t> done(count, 0);
  std::vector<std::int32_t> actions(count, 0);
  std::int64_t remaining = count;
  for (std::uint32_t t = 0; remaining > 0; ++t) {
    for (std::int64_t i = 0; i < count; ++i)
      actions[i] = done[i] ? 0
                           : static_cast<std::int32_t>(
                                 CounterRng(first_seed + i, 0, t, RngStream::Policy)
                                     .uniform_int(static_cast<std::uint32_t>(num_actions_)));
    env->step(actions);
    const auto term = env->terminated();
    const auto trunc = env->truncated();
    for (std::int64_t i = 0; i < count; ++i) {
      if (done[i]) continue;
      games[i].actions.push_back(actions[i]);
      games[i].images.push_back(obs[i]);
      games[i].digits.push_back(digit[i]);
      if (term[i] || trunc[i]) {
        games[i].reached = term[i] != 0;
        done[i] = 1;
        --remaining;
      }
    }
  }
  return games;
}

void GameBuffer::add(std::vector<Game> games) {
  for (auto& g : games) games_.push_back(std::move(g));
  while (static_cast<std::int64_t>(games_.size()) > capacity_) games_.pop_front();
}

void GameBuffer::sample(std::int64_t n, std::int64_t h_max, std::uint64_t seed, std::uint32_t index,
                        SequenceBatch& out) const {
  if (games_.empty()) throw InvalidArgument("GameBuffer::sample: the buffer is empty");
  out.resize(n, h_max);
  for (std::int64_t b = 0; b < n; ++b) {
    CounterRng rng(seed, index, static_cast<std::uint32_t>(b), RngStream::Policy);
    const Game& g = games_[rng.uniform_int(static_cast<std::uint32_t>(games_.size()))];
    const auto start =
        static_cast<std::int64_t>(rng.uniform_int(static_cast<std::uint32_t>(g.length())));
    const auto h =
        1 + static_cast<std::int64_t>(rng.uniform_int(static_cast<std::uint32_t>(h_max)));
    const std::int64_t real = std::min(h, g.length() - start);
    out.goal_image[b] = g.goal_image;
    out.obs[b * (h_max + 1)] = g.images[start];
    for (std::int64_t j = 1; j <= real; ++j) {
      const std::int64_t t = start + j;
      out.obs[b * (h_max + 1) + j] = g.images[t];
      out.actions[b * h_max + j - 1] = g.actions[t - 1];
      out.goal[b * h_max + j - 1] = (t == g.length() && g.reached) ? 1.0f : 0.0f;
      out.weight[b * h_max + j - 1] = 1.0f;
    }
  }
}

}  // namespace shoal::wm
