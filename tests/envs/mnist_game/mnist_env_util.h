#pragma once
// MNIST game test helpers: a small synthetic IDX data set written to a temp dir (no download
// needed), making batches over it, and a uniform random policy that is a pure function of its
// counters.

#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>

#include "batch_envs/registry.h"
#include "core/rng.h"
#include "envs/mnist_game/kernel.h"
#include "io/mnist_files.h"
#include "test_util.h"

namespace shoal::testing {

// `per_digit` images of every digit in a scrambled label order. Image k's first three pixels
// encode its label and id (label, id & 255, id >> 8) so tests can check what they are shown;
// the rest is a pattern that differs between images.
inline MnistSet make_fixture_set(int32_t per_digit = 6) {
  MnistSet set;
  set.images.count = 10 * per_digit;
  set.images.rows = set.images.cols = kMnistSide;
  for (int32_t k = 0; k < set.images.count; ++k) {
    const auto label = static_cast<uint8_t>(k * 3 % 10);
    set.labels.push_back(label);
    for (int32_t p = 0; p < kMnistImageBytes; ++p) {
      uint8_t v = static_cast<uint8_t>((k * 37 + p * 11) & 0xff);
      if (p == 0) v = label;
      if (p == 1) v = static_cast<uint8_t>(k & 0xff);
      if (p == 2) v = static_cast<uint8_t>(k >> 8);
      set.images.pixels.push_back(v);
    }
  }
  set.source = "fixture";
  return set;
}

// Writes the fixture as train-*-ubyte files into a fresh directory for the current test and
// returns the directory.
inline std::string write_fixture_dir(const MnistSet& set = make_fixture_set()) {
  const auto marker = write_temp_file("marker", "");
  const auto dir = (std::filesystem::path(marker).parent_path() / "mnist").string();
  write_mnist(dir, "train", set);
  return dir;
}

inline std::unique_ptr<BatchEnv> make_mnist(int64_t n, nlohmann::json config,
                                            AutoresetMode mode = AutoresetMode::NextStep,
                                            ParallelConfig parallel = {}) {
  MakeOptions options;
  options.num_envs = n;
  options.autoreset = mode;
  options.config = std::move(config);
  options.parallel = parallel;
  return make_env("MnistGame-v0", options);
}

// Uniform random action of env `env` at step t.
inline int32_t random_action(uint64_t env, uint32_t t, int32_t num_actions) {
  CounterRng rng(env, 0, t, RngStream::Policy);
  return static_cast<int32_t>(rng.uniform_int(static_cast<uint32_t>(num_actions)));
}

}  // namespace shoal::testing
