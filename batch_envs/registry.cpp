#include "batch_envs/registry.h"

#include <cstdio>
#include <map>
#include <mutex>
#include <new>

#include "core/aligned_buffer.h"
#include "core/error.h"
#include "envs/cartpole/env.h"
#include "envs/fish_maze/env.h"
#include "envs/mnist_game/env.h"
#include "envs/monster_kong/env.h"

namespace shoal {
namespace {

// Built-ins are listed here rather than self-registered from static initialisers, which a
// static library link would silently drop.
struct Registry {
  std::mutex mutex;
  std::map<std::string, EnvFactory> factories;
  Registry() {
    factories["CartPole-v1"] = make_cartpole;
    factories["FishMaze-v0"] = make_fish_maze;
    factories["MnistGame-v0"] = make_mnist_game;
    factories["MonsterKong-v0"] = make_monster_kong;
  }
};

Registry& registry() {
  static Registry r;
  return r;
}

// The bytes of column storage a batch of n envs allocates, as its AlignedBuffers count them.
std::size_t batch_bytes(const EnvFactory& factory, const MakeOptions& options, int64_t n) {
  std::size_t bytes = 0;
  {
    const CountAlignedBytes count(bytes);
    factory(options.config, n, options.autoreset);
  }
  return bytes;
}

// A batch that could not be allocated: measure what one env costs on two small batches (64 and
// 128 envs, whole cache lines, so the difference is exact) and say what the full one needs.
[[noreturn]] void throw_allocation_error(const std::string& id, const EnvFactory& factory,
                                         const MakeOptions& options) {
  const std::string what = id + ": a batch of " + std::to_string(options.num_envs) + " envs";
  std::size_t small = 0, large = 0;
  try {
    small = batch_bytes(factory, options, 64);
    large = batch_bytes(factory, options, 128);
  } catch (const std::exception&) {
    throw AllocationError(what + " could not be allocated");
  }
  const double per_env = static_cast<double>(large - small) / 64.0;
  const double fixed = static_cast<double>(small) - 64.0 * per_env;
  const double needed = fixed + per_env * static_cast<double>(options.num_envs);
  char text[200];
  std::snprintf(text, sizeof text,
                " needs %.0f bytes (%.1f GB, %.0f per env) and they could not be allocated", needed,
                needed / 1e9, per_env);
  throw AllocationError(what + text);
}

}  // namespace

void register_env(const std::string& id, EnvFactory factory) {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  if (!r.factories.emplace(id, std::move(factory)).second)
    throw InvalidArgument("env id '" + id + "' is already registered");
}

std::vector<std::string> registered_envs() {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> ids;
  for (const auto& [id, f] : r.factories) ids.push_back(id);
  return ids;
}

std::unique_ptr<BatchEnv> make_env(const std::string& id, const MakeOptions& options) {
  EnvFactory factory;
  {
    auto& r = registry();
    std::lock_guard lock(r.mutex);
    auto it = r.factories.find(id);
    if (it == r.factories.end()) {
      std::string ids;
      for (const auto& [k, f] : r.factories) ids += (ids.empty() ? "" : ", ") + k;
      throw InvalidArgument("unknown env id '" + id + "'; registered: " + ids);
    }
    factory = it->second;
  }
  if (options.num_envs < 1)
    throw InvalidArgument(id + ": num_envs = " + std::to_string(options.num_envs) +
                          ", expected at least 1");
  std::unique_ptr<BatchEnv> env;
  try {
    env = factory(options.config, options.num_envs, options.autoreset);
  } catch (const std::bad_alloc&) {
    throw_allocation_error(id, factory, options);
  }
  env->set_parallel(options.parallel);
  return env;
}

}  // namespace shoal
