#pragma once
// Env configs: JSON objects whose keys and defaults each env type declares. A user's config is
// merged into the defaults; unknown keys and wrongly typed or out-of-range values are errors
// that name the env, the key, the value and what was expected.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>

namespace shoal {

// defaults ∪ user, where every user key must exist in defaults with a value of the same kind
// (numbers interchange between integer and float only where the default is a float).
nlohmann::json merge_config(const std::string& env_id, const nlohmann::json& defaults,
                            const nlohmann::json& user);

int64_t config_int(const std::string& env_id, const nlohmann::json& config, const std::string& key,
                   int64_t min, int64_t max);
double config_double(const std::string& env_id, const nlohmann::json& config,
                     const std::string& key);
// A number that must be finite and > 0 (a physics constant): ConfigError "<env>: config key
// '<key>' = <value> must be a positive number" otherwise.
double config_positive(const std::string& env_id, const nlohmann::json& config,
                       const std::string& key);
std::string config_string(const std::string& env_id, const nlohmann::json& config,
                          const std::string& key);

}  // namespace shoal
