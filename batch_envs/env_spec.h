#pragma once
// What an env type is, declared as data: its id, its config (defaults merged with the user's
// values) and the shapes of its observation and action arrays. Computed once per batch.

#include <cstddef>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace shoal {

enum class DType : uint8_t { UInt8, Int32, Float32 };

std::size_t dtype_size(DType dtype);
const char* dtype_name(DType dtype);

// One env's slice of a batch array: the batch array has shape [N, shape...].
struct ArraySpec {
  std::string name;
  DType dtype = DType::Int32;
  std::vector<int64_t> shape;                 // per env; empty for a scalar
  double low = 0, high = 0;                   // inclusive value range, the same for every element
  std::vector<double> low_elems, high_elems;  // per-element bounds where they differ, else empty

  int64_t row_elems() const;
  std::size_t row_bytes() const {
    return static_cast<std::size_t>(row_elems()) * dtype_size(dtype);
  }
};

struct EnvSpec {
  std::string id;
  nlohmann::json config;  // every key with its effective value
  ArraySpec observation;
  ArraySpec action;  // scalar int32 in [0, num_actions)
  int32_t num_actions = 0;
  std::vector<std::string> action_names;  // (num_actions) what each action does, for people
  // Envs played on a grid of cells (a maze, a map): its size, else 0 x 0. Observations that
  // show the grid list its cells row-major.
  int32_t grid_rows = 0, grid_cols = 0;
  int32_t max_episode_steps = 0;       // episodes end with `truncated` when their length reaches it
  std::vector<std::string> info_keys;  // int32 per-env episode statistics beyond return/length
  // Per-env output arrays beyond the observation (e.g. a goal image), read with
  // BatchEnv::output(name); updated by every reset and step like the observation.
  std::vector<ArraySpec> outputs;
  double bytes_per_step = 0;  // bytes one env step reads and writes in batch memory (bench)
};

// The keys every env has, with their defaults: "max_episode_steps" (the time limit; each env
// gives its own default).
nlohmann::json common_config_defaults(int32_t max_episode_steps);

// What every env's spec starts from: the id, the config (env_defaults, then the common keys,
// then the user's values merged onto them by merge_config's rules) and max_episode_steps from
// it, in [1, 2^30]. ConfigError naming the env, the key and the value otherwise.
EnvSpec common_env_spec(const std::string& id, const nlohmann::json& env_defaults,
                        int32_t default_max_episode_steps, const nlohmann::json& user_config);

// A discrete action space of the named actions: `action` a scalar int32 in [0, names.size()).
void set_discrete_actions(EnvSpec& spec, std::vector<std::string> names);

// The index of the action called `name` (InvalidArgument listing the names otherwise).
int32_t action_index(const EnvSpec& spec, const std::string& name);

}  // namespace shoal
