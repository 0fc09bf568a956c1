#pragma once
// "MnistGame-v0": the MNIST game of docs/mnist_game.md (from the thesis "Learning Environment
// Simulators from Sparse Signals") as a batch env.
//
// Each episode draws a goal digit from the configured targets and a start digit uniformly from
// the other nine. An action applies its op mod 10 to the hidden digit; every step shows a fresh
// random image of the new digit; reaching the goal gives reward 1 and ends the episode.
// Observation ("obs" config): "pixels" uint8 [28, 28], "index" int32 image id into the loaded
// set, or "digit" int32 true digit. Output "goal": the goal image in the same mode, drawn at
// reset. Info keys (int32, current state): "digit", "image", "goal_digit", "goal_image".
// With one target (the default [0]) this is the author's game; with several, the goal image
// says which one this episode is after, and only that one ends it.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "batch_envs/batch_env.h"
#include "envs/mnist_game/kernel.h"
#include "io/mnist_files.h"

namespace shoal {

template <MnistObs Obs>
struct MnistGameEnv {
  using Model = MnistGameModel;
  using State = MnistGameState<Obs>;

  static void reset(const Model& m, State& s, int64_t i, CounterRng& rng) {
    mnist_game_reset(m, s, i, rng);
  }
  static void clear_stats(State&, int64_t) {}
  using Stepper = MnistGameStepper<Obs>;
  static const std::byte* observation(const State& s) {
    if constexpr (Obs == MnistObs::Pixels) return as_bytes(s.pixels.data());
    if constexpr (Obs == MnistObs::Index) return as_bytes(s.image.data());
    return as_bytes(s.digit.data());
  }
  // Output 0: the goal observation.
  static const std::byte* output(const State& s, std::size_t) {
    if constexpr (Obs == MnistObs::Pixels) return as_bytes(s.goal_pixels.data());
    if constexpr (Obs == MnistObs::Index) return as_bytes(s.goal_image.data());
    return as_bytes(s.goal.data());
  }
  static const int32_t* info(const State& s, std::size_t key) {
    const int32_t* columns[] = {s.digit.data(), s.image.data(), s.goal.data(), s.goal_image.data()};
    return columns[key];
  }
  template <class F>
  static void columns(State& s, F&& f) {
#define SHOAL_MNIST_VISIT(name) f(#name, s.name);
    SHOAL_MNIST_FIELDS(SHOAL_MNIST_VISIT)
#undef SHOAL_MNIST_VISIT
    f("pixels", s.pixels);
    f("goal_pixels", s.goal_pixels);
  }

 private:
  template <class T>
  static const std::byte* as_bytes(const T* p) {
    return reinterpret_cast<const std::byte*>(p);
  }
};

// One action: "+k", "-k" or "*k" with k in 0-9, applied mod 10.
struct MnistOp {
  char kind = '+';
  int32_t operand = 0;
  int32_t apply(int32_t digit) const;
  std::string text() const;
};

// An op list: a preset name ("linear" = -1,+1; "linear4" = -1,+1,-1,+1 as in the author's gym
// env; "complex" = +0,+1,*2,*3) or comma-separated ops such as "+1,-1,*2". ConfigError quoting
// the offending text for an unknown op, an operand out of 0-9 or an empty list.
std::vector<MnistOp> parse_mnist_ops(const std::string& text);

// Default config: {"ops": "linear", "targets": [0], "obs": "pixels", "max_episode_steps": 100,
// "data_dir": "", "split": "train"}. "ops" may also be a JSON array of op strings. "data_dir"
// empty means $SHOAL_MNIST_DIR, then the source tree's data/mnist (scripts/fetch_mnist.sh).
// The observation and goal ranges are known once the data set is loaded; make_mnist_game fills
// them in.
EnvSpec mnist_game_spec(const nlohmann::json& user_config);

// Groups a loaded set's images by digit. FileError naming the source if a digit has no image or
// the images are not 28x28.
std::shared_ptr<const MnistImagePool> make_mnist_pool(const MnistSet& set);

// The pool of the files found for (data_dir, split), loaded once per process while any env
// holds it (keyed by path and modification time). Errors as find_mnist / load_mnist.
std::shared_ptr<const MnistImagePool> load_mnist_pool(const std::string& data_dir,
                                                      const std::string& split);

// The model of a spec's config over a pool.
MnistGameModel build_mnist_game_model(const EnvSpec& spec,
                                      std::shared_ptr<const MnistImagePool> pool);

std::unique_ptr<BatchEnv> make_mnist_game(const nlohmann::json& user_config, int64_t num_envs,
                                          AutoresetMode mode);
// The same over a given pool (part of a data set, such as the world model's held-out digits)
// instead of the files that "data_dir" and "split" name, which are then not read.
std::unique_ptr<BatchEnv> make_mnist_game_on_pool(const nlohmann::json& user_config,
                                                  int64_t num_envs, AutoresetMode mode,
                                                  std::shared_ptr<const MnistImagePool> pool);

}  // namespace shoal
