// The perf gate's fixed-work driver (docs/perf_gate.md): steps a batch of one env type for a
// fixed number of steps on one thread (the bench's random actions, NextStep autoreset) and marks
// the measured steps with callgrind's start/stop requests, so that
//   valgrind --tool=callgrind --instr-atstart=no gate_step_count ENV CONFIG NUM_ENVS STEPS
// reports the instructions of exactly STEPS x NUM_ENVS agent steps, the same count every run.
// Prints one JSON line (what was run and a hash of the final observations and rewards).
//
// SHOAL_GATE_INJECT_SLOWDOWN=F (F >= 1) also steps a second env of the same type inside the
// measured region, with (F - 1) x NUM_ENVS envs, at every step: an artificial slow-down of F
// times the kernel work (plus one call's fixed cost), fine enough for the gate's own tests to
// check both sides of its 3 % threshold. `gate_step_count --info` prints the compiler and flags.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "batch_envs/registry.h"
#include "bench/throughput.h"
#include "io/mnist_files.h"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
constexpr bool kCallgrindRequests = true;
#else
// Without the requests nothing would be counted; --info says so and the gate refuses to run.
constexpr bool kCallgrindRequests = false;
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

namespace {

// A small synthetic MNIST set (100 images per digit, deterministic pixels), so that the
// MnistGame case does not depend on the downloaded data. The kernel's work per step does not
// depend on pixel values.
std::string write_synthetic_mnist() {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("shoal_gate_mnist_" + std::to_string(getpid()));
  shoal::MnistSet set;
  set.images.count = 1000;
  set.images.rows = 28;
  set.images.cols = 28;
  set.images.pixels.resize(std::size_t{1000} * 28 * 28);
  for (std::size_t k = 0; k < set.images.pixels.size(); ++k)
    set.images.pixels[k] = static_cast<uint8_t>((k * 2654435761u) >> 24);
  for (int32_t i = 0; i < 1000; ++i) set.labels.push_back(static_cast<uint8_t>(i % 10));
  shoal::write_mnist(dir.string(), "train", set);
  return dir.string();
}

double inject_factor() {
  const char* env = std::getenv("SHOAL_GATE_INJECT_SLOWDOWN");
  if (env == nullptr || *env == '\0') return 1.0;
  const double f = std::atof(env);
  if (!(f >= 1.0) || f > 10.0) {
    std::fprintf(stderr, "SHOAL_GATE_INJECT_SLOWDOWN=%s: expected a factor in [1, 10]\n", env);
    std::exit(2);
  }
  return f;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc == 2 && std::string(argv[1]) == "--info") {
    const nlohmann::json info = {{"compiler", SHOAL_GATE_COMPILER},
                                 {"flags", SHOAL_GATE_FLAGS},
                                 {"callgrind_requests", kCallgrindRequests}};
    std::printf("%s\n", info.dump().c_str());
    return 0;
  }
  if (argc != 5) {
    std::fprintf(stderr, "usage: %s ENV CONFIG_JSON NUM_ENVS STEPS | --info\n", argv[0]);
    return 2;
  }
  shoal::MakeOptions options;
  options.num_envs = std::atoll(argv[3]);
  options.config = nlohmann::json::parse(argv[2]);
  options.parallel = {1, 0};
  const std::string id = argv[1];
  const std::string config_text = argv[2];
  const int steps = std::atoi(argv[4]);
  const double inject = inject_factor();
  std::string mnist_dir;
  if (id == "MnistGame-v0" && !options.config.contains("data_dir")) {
    mnist_dir = write_synthetic_mnist();
    options.config["data_dir"] = mnist_dir;
  }

  auto env = shoal::make_env(id, options);
  env->reset(uint64_t{1});
  const auto num_actions = static_cast<uint32_t>(env->spec().num_actions);
  const auto actions_of = [&](int64_t n) {
    std::vector<std::vector<int32_t>> a(steps, std::vector<int32_t>(n));
    for (int t = 0; t < steps; ++t)
      for (int64_t i = 0; i < n; ++i)
        a[t][i] = shoal::bench_action(i, static_cast<uint32_t>(t), num_actions);
    return a;
  };
  const auto actions = actions_of(options.num_envs);
  // The injected work: a shadow batch of (F - 1) x NUM_ENVS envs stepped with the main one.
  const int64_t shadow_envs = std::llround((inject - 1.0) * static_cast<double>(options.num_envs));
  std::unique_ptr<shoal::BatchEnv> shadow;
  std::vector<std::vector<int32_t>> shadow_actions;
  if (shadow_envs > 0) {
    shoal::MakeOptions shadow_options = options;
    shadow_options.num_envs = shadow_envs;
    shadow = shoal::make_env(id, shadow_options);
    shadow->reset(uint64_t{1});
    shadow_actions = actions_of(shadow_envs);
  }

  // A few unmeasured steps first, so that the measured ones are not the first of an episode.
  for (int t = 0; t < 5 && t < steps; ++t) {
    env->step(actions[t]);
    if (shadow) shadow->step(shadow_actions[t]);
  }
  CALLGRIND_START_INSTRUMENTATION;
  for (int t = 0; t < steps; ++t) {
    env->step(actions[t]);
    if (shadow) shadow->step(shadow_actions[t]);
  }
  CALLGRIND_STOP_INSTRUMENTATION;

  uint64_t h = 0;
  for (auto b : env->observation_bytes()) h = h * 131 + static_cast<uint8_t>(b);
  for (float r : env->reward()) h = h * 7 + static_cast<uint64_t>(std::lround(r * 10));
  char hash[32];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(h));
  const nlohmann::json out = {
      {"env", id},      {"config", config_text},      {"num_envs", options.num_envs},
      {"steps", steps}, {"shadow_envs", shadow_envs}, {"hash", hash}};
  std::printf("%s\n", out.dump().c_str());
  if (!mnist_dir.empty()) std::filesystem::remove_all(mnist_dir);
  return 0;
}
