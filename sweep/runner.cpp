#include "sweep/runner.h"

#include <map>
#include <mutex>

#include "core/error.h"
#include "sweep/a3c_generalize_runner.h"
#include "sweep/a3c_runner.h"
#include "sweep/bench_runner.h"
#include "sweep/nexting_runner.h"
#include "sweep/rollout_runner.h"
#include "sweep/worldmodel_runner.h"

namespace shoal::sweep {
namespace {

// Built-in kinds are listed here, not self-registered from static initialisers, which a
// static-library link would silently drop. One line per kind.
struct Registry {
  std::mutex mutex;
  std::map<std::string, RunnerKind> kinds{
      {"rollout", rollout_runner()},
      {"nexting", nexting_runner()},
      {"worldmodel", worldmodel_runner()},
      {"a3c_pretrain", a3c_pretrain_runner()},
      {"a3c_finetune", a3c_finetune_runner()},
      {"a3c_generalize", a3c_generalize_runner()},
      {"bench", bench_runner()},
  };
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

const RunnerKind& find_runner(const std::string& kind) {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  const auto it = r.kinds.find(kind);
  if (it != r.kinds.end()) return it->second;
  std::string names;
  for (const auto& [k, v] : r.kinds) names += (names.empty() ? "" : ", ") + k;
  throw ConfigError("unknown runner '" + kind + "'; registered runners: " + names);
}

std::vector<std::string> registered_runners() {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  std::vector<std::string> names;
  for (const auto& [k, v] : r.kinds) names.push_back(k);
  return names;
}

void register_runner(const std::string& kind, RunnerKind runner) {
  auto& r = registry();
  std::lock_guard lock(r.mutex);
  if (!r.kinds.emplace(kind, std::move(runner)).second)
    throw InvalidArgument("runner '" + kind + "' is already registered");
}

uint64_t mix_seed(uint64_t seed) {
  uint64_t z = seed + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}

}  // namespace shoal::sweep
