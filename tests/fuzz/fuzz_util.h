#pragma once
// Helpers shared by the libFuzzer targets (docs/fuzzing.md).

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "batch_envs/batch_env.h"

namespace shoal::fuzz {

// A property the parsers promise (not an input error): abort so that libFuzzer keeps the input.
#define SHOAL_FUZZ_CHECK(cond)                                                           \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "%s:%d: fuzz check failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (0)

// A per-process scratch file (the envs load maps by path).
inline std::string scratch_path(const std::string& name) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("shoal_fuzz_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  return (dir / name).string();
}

inline void write_file(const std::string& path, std::string_view bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), bytes.size());
}

// Resets a small batch and steps it with every action in turn: a config or map the parsers
// accepted must give an env that runs.
inline void exercise(BatchEnv& env, int steps) {
  env.reset(uint64_t{7});
  const int64_t n = env.num_envs();
  const int32_t actions = env.spec().num_actions;
  SHOAL_FUZZ_CHECK(actions > 0);
  std::vector<int32_t> a(n);
  for (int t = 0; t < steps; ++t) {
    for (int64_t i = 0; i < n; ++i) a[i] = static_cast<int32_t>((t + i) % actions);
    env.step(a);
  }
}

}  // namespace shoal::fuzz
