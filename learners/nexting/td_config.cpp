#include "learners/nexting/td_config.h"

#include <cmath>
#include <sstream>

#include "core/error.h"

namespace shoal {
namespace {

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

}  // namespace

void validate(const TdConfig& c) {
  if (c.gammas.empty()) throw ConfigError("TD config: gammas is empty; need at least one");
  for (std::size_t i = 0; i < c.gammas.size(); ++i) {
    const float g = c.gammas[i];
    if (!(g >= 0.0f && g < 1.0f))
      throw ConfigError("TD config: gammas[" + std::to_string(i) + "] = " + num(g) +
                        " is outside [0, 1)");
  }
  if (!(c.lambda >= 0.0f && c.lambda <= 1.0f))
    throw ConfigError("TD config: lambda = " + num(c.lambda) + " is outside [0, 1]");
  if (!(c.alpha > 0.0f && std::isfinite(c.alpha)))
    throw ConfigError("TD config: alpha = " + num(c.alpha) + " must be a finite number > 0");
  if (c.num_features < 1)
    throw ConfigError("TD config: num_features = " + std::to_string(c.num_features) +
                      " must be >= 1");
  if (c.num_active < 1 || c.num_active > c.num_features)
    throw ConfigError("TD config: num_active = " + std::to_string(c.num_active) +
                      " is outside [1, num_features = " + std::to_string(c.num_features) + "]");
}

TdConfig td_config_from_json(const nlohmann::json& j, TdConfig c) {
  if (!j.is_object()) throw ConfigError("TD config: expected a JSON object, got " + j.dump());
  for (const auto& [key, value] : j.items()) {
    try {
      if (key == "gammas") {
        c.gammas = value.get<std::vector<float>>();
      } else if (key == "lambda") {
        c.lambda = value.get<float>();
      } else if (key == "alpha") {
        c.alpha = value.get<float>();
      } else if (key == "trace") {
        const auto s = value.get<std::string>();
        if (s == "accumulating") {
          c.trace = TraceKind::Accumulating;
        } else if (s == "replacing") {
          c.trace = TraceKind::Replacing;
        } else {
          throw ConfigError("TD config: trace = \"" + s +
                            "\"; expected \"accumulating\" or \"replacing\"");
        }
      } else {
        throw ConfigError("TD config: unknown key \"" + key +
                          "\"; known: gammas, lambda, alpha, trace");
      }
    } catch (const nlohmann::json::exception&) {
      throw ConfigError("TD config: \"" + key + "\" has the wrong type: " + value.dump());
    }
  }
  return c;
}

const char* to_string(TraceKind kind) {
  return kind == TraceKind::Accumulating ? "accumulating" : "replacing";
}

}  // namespace shoal
