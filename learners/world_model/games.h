#pragma once
// Experience for the world model: random-policy games of MnistGame-v0, generated in batches by
// the engine (index observations, so a game is a list of image ids into the shared pool), kept in
// a replay buffer of whole games, and cut into padded subsequences for training.

#include <cstdint>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "batch_envs/batch_env.h"
#include "core/rng.h"
#include "envs/mnist_game/image_pool.h"
#include "learners/world_model/model.h"

namespace shoal::wm {

// One episode: images[0..L] (ids of o_0..o_L), digits[0..L] (true states), actions[0..L-1];
// reached = the episode ended at the goal on its last step (else it was cut at the step limit).
struct Game {
  std::vector<std::int32_t> images, digits, actions;
  std::int32_t goal_image = 0;
  std::int32_t goal_digit = 0;
  bool reached = false;
  std::int64_t length() const { return static_cast<std::int64_t>(actions.size()); }
};

// The engine side: a batch env of the configured game plus its image pool and transition table.
class GameSource {
 public:
  // Games over the images of `pool` (the trained-on or the held-out part of a data split).
  // ConfigError as MnistGame-v0 for a bad op list.
  GameSource(const std::string& ops, std::shared_ptr<const MnistImagePool> pool,
             std::int64_t max_steps, int threads);
  // Games over every image of the train files found for data_dir; FileError when missing.
  GameSource(const std::string& ops, const std::string& data_dir, std::int64_t max_steps,
             int threads);

  std::int32_t num_actions() const { return num_actions_; }
  const MnistImagePool& pool() const { return *pool_; }
  // The digit reached by action a from digit d.
  std::int32_t next_digit(std::int32_t d, std::int32_t a) const {
    return next_[d * num_actions_ + a];
  }

  // `count` games under the uniform random policy; game g has env seed `first_seed + g` and its
  // actions are drawn from CounterRng(first_seed + g, 0, step, Policy), so a game depends only on
  // its seed. Generated as one engine batch.
  std::vector<Game> random_games(std::int64_t count, std::uint64_t first_seed);

  // A fresh batch env of `count` games (index observations) reset with first_seed, for the
  // planner evaluation.
  std::unique_ptr<BatchEnv> make_batch(std::int64_t count, std::uint64_t first_seed) const;

 private:
  std::string ops_;
  std::int64_t max_steps_;
  int threads_;
  std::int32_t num_actions_ = 0;
  std::vector<std::int32_t> next_;
  std::shared_ptr<const MnistImagePool> pool_;
};

// The buffer of the most recent `capacity` games.
class GameBuffer {
 public:
  explicit GameBuffer(std::int64_t capacity) : capacity_(capacity) {}
  void add(std::vector<Game> games);
  std::int64_t size() const { return static_cast<std::int64_t>(games_.size()); }
  const Game& game(std::int64_t i) const { return games_[i]; }

  // `n` subsequences for batch `index`: a game uniformly, a start uniformly among its
  // transitions, a length uniformly in 1..h_max; steps past the game's end are padding. The
  // draws come from CounterRng(seed, index, b, Policy): the batch depends only on (seed, index).
  void sample(std::int64_t n, std::int64_t h_max, std::uint64_t seed, std::uint32_t index,
              SequenceBatch& out) const;

 private:
  std::int64_t capacity_;
  std::deque<Game> games_;
};

}  // namespace shoal::wm
