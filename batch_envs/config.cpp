#include "batch_envs/config.h"

#include <cmath>

#include "core/error.h"

namespace shoal {
namespace {

bool same_kind(const nlohmann::json& def, const nlohmann::json& value) {
  if (def.is_number_float()) return value.is_number();
  if (def.is_number_integer()) return value.is_number_integer();
  return def.type() == value.type();
}

std::string kind_name(const nlohmann::json& def) {
  if (def.is_number_float()) return "a number";
  if (def.is_number_integer()) return "an integer";
  return std::string("a ") + def.type_name();
}

}  // namespace

nlohmann::json merge_config(const std::string& env_id, const nlohmann::json& defaults,
                            const nlohmann::json& user) {
  nlohmann::json merged = defaults;
  if (user.is_null()) return merged;
  if (!user.is_object())
    throw ConfigError(env_id + ": config must be a JSON object, got " + user.dump());
  for (const auto& [key, value] : user.items()) {
    if (!defaults.contains(key)) {
      std::string keys;
      for (const auto& [k, v] : defaults.items()) keys += (keys.empty() ? "" : ", ") + k;
      throw ConfigError(env_id + ": unknown config key '" + key + "'; valid keys: " + keys);
    }
    if (!same_kind(defaults[key], value))
      throw ConfigError(env_id + ": config key '" + key + "' = " + value.dump() + " must be " +
                        kind_name(defaults[key]));
    merged[key] = value;
  }
  return merged;
}

int64_t config_int(const std::string& env_id, const nlohmann::json& config, const std::string& key,
                   int64_t min, int64_t max) {
  const auto value = config.at(key).get<int64_t>();
  if (value < min || value > max)
    throw ConfigError(env_id + ": config key '" + key + "' = " + std::to_string(value) +
                      " is out of range [" + std::to_string(min) + ", " + std::to_string(max) +
                      "]");
  return value;
}

double config_double(const std::string&, const nlohmann::json& config, const std::string& key) {
  return config.at(key).get<double>();
}

double config_positive(const std::string& env_id, const nlohmann::json& config,
                       const std::string& key) {
  const double v = config_double(env_id, config, key);
  if (!(v > 0) || !std::isfinite(v))
    throw ConfigError(env_id + ": config key '" + key + "' = " + std::to_string(v) +
                      " must be a positive number");
  return v;
}

std::string config_string(const std::string&, const nlohmann::json& config,
                          const std::string& key) {
  return config.at(key).get<std::string>();
}

}  // namespace shoal
