#include "batch_envs/registry.h"

#include <map>
#include <mutex>

#include "batch_envs/cartpole_env.h"
#include "batch_envs/fish_maze_env.h"
#include "batch_envs/mnist_game_env.h"
#include "batch_envs/monster_kong_env.h"
#include "kernels/error.h"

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
  auto env = factory(options.config, options.num_envs, options.autoreset);
  env->set_parallel(options.parallel);
  return env;
}

}  // namespace shoal
