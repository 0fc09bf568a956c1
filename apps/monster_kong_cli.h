#pragma once
// Shared by `shoal trace` and `shoal render` for MonsterKong-v0: action scripts and the
// one-frame-per-action replay batch.

#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "batch_envs/batch_env.h"

namespace shoal::cli {

// "right*7,jump,right*8" -> actions; names left, right, jump, up, down, stay; `name*N` repeats.
// InvalidArgument naming the bad item.
std::vector<int32_t> parse_kong_actions(const std::string& script);

// A one-env MonsterKong-v0 batch on the given map (a path or a shipped name) with action repeat
// 1 and grid observations, merged over the user's config, reset with `seed`.
std::unique_ptr<BatchEnv> make_kong_replay(const std::string& map, nlohmann::json config,
                                           uint64_t seed);

}  // namespace shoal::cli
