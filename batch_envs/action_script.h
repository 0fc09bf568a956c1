#pragma once
// Action scripts for replays (`shoal trace`, `shoal render`): "right*7,jump,right*8" is seven
// `right`, one `jump`, eight `right`, by the names in the env's spec (EnvSpec::action_names).

#include <cstdint>
#include <string>
#include <vector>

#include "batch_envs/env_spec.h"

namespace shoal {

// The actions of `script`. InvalidArgument naming the bad item and the env's action names for an
// unknown name, or the count for a repeat outside [1, 1000000].
std::vector<int32_t> parse_action_script(const EnvSpec& spec, const std::string& script);

}  // namespace shoal
