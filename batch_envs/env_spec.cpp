#include "batch_envs/env_spec.h"

#include "batch_envs/config.h"
#include "core/error.h"

namespace shoal {

std::size_t dtype_size(DType dtype) {
  switch (dtype) {
    case DType::UInt8:
      return 1;
    case DType::Int32:
      return 4;
    case DType::Float32:
      return 4;
  }
  return 0;
}

const char* dtype_name(DType dtype) {
  switch (dtype) {
    case DType::UInt8:
      return "uint8";
    case DType::Int32:
      return "int32";
    case DType::Float32:
      return "float32";
  }
  return "?";
}

int64_t ArraySpec::row_elems() const {
  int64_t n = 1;
  for (int64_t d : shape) n *= d;
  return n;
}

nlohmann::json common_config_defaults(int32_t max_episode_steps) {
  return {{"max_episode_steps", max_episode_steps}};
}

EnvSpec common_env_spec(const std::string& id, const nlohmann::json& env_defaults,
                        int32_t default_max_episode_steps, const nlohmann::json& user_config) {
  nlohmann::json defaults = env_defaults;
  defaults.update(common_config_defaults(default_max_episode_steps));
  EnvSpec spec;
  spec.id = id;
  spec.config = merge_config(id, defaults, user_config);
  spec.max_episode_steps =
      static_cast<int32_t>(config_int(id, spec.config, "max_episode_steps", 1, 1 << 30));
  return spec;
}

void set_discrete_actions(EnvSpec& spec, std::vector<std::string> names) {
  spec.num_actions = static_cast<int32_t>(names.size());
  spec.action = {"action", DType::Int32, {}, 0, static_cast<double>(spec.num_actions - 1)};
  spec.action_names = std::move(names);
}

int32_t action_index(const EnvSpec& spec, const std::string& name) {
  for (std::size_t a = 0; a < spec.action_names.size(); ++a)
    if (spec.action_names[a] == name) return static_cast<int32_t>(a);
  std::string names;
  for (const auto& n : spec.action_names) names += (names.empty() ? "" : ", ") + n;
  throw InvalidArgument(spec.id + ": no action '" + name + "'; its actions are " + names);
}

}  // namespace shoal
