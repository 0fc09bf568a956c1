#pragma once
// A worldmodel run of a fraction of a second: the toy glyph data set (synthetic MNIST-format
// images, tests/learners/world_model/wm_test_util.h) in a scratch folder, a tiny model, a few
// thousand subsequences and a small evaluation.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "io/mnist_files.h"
#include "learners/world_model/wm_test_util.h"

namespace shoal::sweep::testing {

// Writes the glyph set's train files into dir/mnist and returns that folder.
inline std::string write_glyph_data(const std::filesystem::path& dir) {
  const auto data = dir / "mnist";
  write_mnist(data.string(), "train", shoal::testing::make_glyph_set(12));
  return data.string();
}

inline nlohmann::json tiny_worldmodel_params(const std::string& data_dir) {
  return {{"data_dir", data_dir},
          {"samples", 1600},
          {"batch", 32},
          {"lr", 3e-3},
          {"eval_games", 60},
          {"nmi_sequences", 60},
          {"nmi_steps", 3},
          {"kmeans_restarts", 2},
          {"kmeans_iterations", 20},
          {"learner",
           {{"latent", 16},
            {"channels", 4},
            {"goal_hidden", 16},
            {"chunk", 16},
            {"initial_games", 40},
            {"round_subsequences", 800}}}};
}

}  // namespace shoal::sweep::testing
