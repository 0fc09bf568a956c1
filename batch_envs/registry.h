#pragma once
// Env ids ("FishMaze-v0") to factories.

#include <cstdint>
#include <functional>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "batch_envs/batch_env.h"
#include "io/mnist_files.h"

namespace shoal {

struct MakeOptions {
  int64_t num_envs = 1;
  AutoresetMode autoreset = AutoresetMode::NextStep;
  nlohmann::json config = nlohmann::json::object();  // merged into the env's defaults
  ParallelConfig parallel;
};

using EnvFactory =
    std::function<std::unique_ptr<BatchEnv>(const nlohmann::json&, int64_t, AutoresetMode)>;

// Builds a batch of the named env type. InvalidArgument for an unknown id (the message lists the
// registered ones); ConfigError / FileError from the env's own checks.
std::unique_ptr<BatchEnv> make_env(const std::string& id, const MakeOptions& options = {});

// Registered ids, sorted.
std::vector<std::string> registered_envs();

// Adds an env type; InvalidArgument if the id is taken. Built-in envs are registered on first use.
void register_env(const std::string& id, EnvFactory factory);

// In a program built against an installed package, its package config defines
// SHOAL_INSTALLED_DATA_DIR (cmake/shoalConfig.cmake.in); registering it before main lets the
// library find the installed data even when the package was moved or copied elsewhere.
#ifdef SHOAL_INSTALLED_DATA_DIR
namespace detail {
inline const bool installed_data_dir_registered =
    (register_installed_data_dir(SHOAL_INSTALLED_DATA_DIR), true);
}  // namespace detail
#endif

}  // namespace shoal
