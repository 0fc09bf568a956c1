#pragma once
// Looking at one Monster Kong env of a batch from outside: the replay batch of `shoal trace` and
// `shoal render`, the physics record of a frame, its pictures, and contact sheets of generated
// levels. The CLI calls these and never sees the env's state or model.

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "batch_envs/batch_env.h"
#include "io/png.h"

namespace shoal {

// A one-env MonsterKong-v0 batch on `map` (a path or a shipped name) or on the first level of
// the config's level range, with action repeat 1 and grid observations merged over the user's
// config, reset with `seed`. InvalidArgument when neither or both of map and range are given.
std::unique_ptr<BatchEnv> make_kong_replay(const std::string& map, nlohmann::json config,
                                           uint64_t seed);

// Env i's physics after the last call: box origin (x, y), centre (cx, cy), vertical speed,
// jumping and on-ladder flags. InvalidArgument for a batch that is not MonsterKong-v0.
nlohmann::json kong_physics_record(const BatchEnv& env, int64_t i);

// "win", "fire", "monster" for the info "cause" of an ended episode, else null.
const char* kong_cause_name(int32_t cause);

// Env i's current frame: the full-resolution RGB screen and the 42 x 42 grayscale observation.
struct KongPictures {
  Image rgb;
  Image gray;
};
KongPictures kong_pictures(const BatchEnv& env, int64_t i);

// A contact sheet of the first n levels of the config's level range: each level's start frame at
// half resolution, in rows of ceil(sqrt(n)), reading order by id. first_id gets the range start.
Image kong_level_sheet(nlohmann::json config, int32_t n, int64_t& first_id);

}  // namespace shoal
