#include "batch_envs/action_script.h"

#include <algorithm>

#include "core/error.h"

namespace shoal {

std::vector<int32_t> parse_action_script(const EnvSpec& spec, const std::string& script) {
  std::vector<int32_t> out;
  std::size_t pos = 0;
  while (pos <= script.size()) {
    const std::size_t comma = std::min(script.find(',', pos), script.size());
    std::string item = script.substr(pos, comma - pos);
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    std::string name = item;
    long count = 1;
    if (const auto star = item.find('*'); star != std::string::npos) {
      name = item.substr(0, star);
      std::size_t used = 0;
      try {
        count = std::stol(item.substr(star + 1), &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used == 0 || used != item.size() - star - 1 || count < 1 || count > 1000000)
        throw InvalidArgument("--actions item '" + item +
                              "': the repeat count must be an integer in [1, 1000000]");
    }
    const auto it = std::find(spec.action_names.begin(), spec.action_names.end(), name);
    if (it == spec.action_names.end()) {
      std::string names;
      for (const auto& n : spec.action_names) names += (names.empty() ? "" : ", ") + n;
      throw InvalidArgument("--actions item '" + item + "': unknown action; " + spec.id +
                            "'s actions are " + names + " (optionally name*N)");
    }
    out.insert(out.end(), static_cast<std::size_t>(count),
               static_cast<int32_t>(it - spec.action_names.begin()));
    pos = comma + 1;
  }
  return out;
}

}  // namespace shoal
