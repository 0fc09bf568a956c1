#pragma once
// Level ranges of MonsterKong-v0 (docs/monster_kong.md, "Generated levels"), Procgen's
// num_levels / start_level: the env config's "levels" object names a family, a first id and a
// count, and every episode plays a level drawn from that range.
//
//   "levels": {"family": "target", "start": 0, "count": 1000,
//              "rows": 16, "cols": 16, "floors": [2, 4], "ladders": [1, 2], "gaps": [0, 2],
//              "pits": [0, 2], "monsters": [1, 2]}
//
// Knobs are inclusive [lo, hi] ranges (or one number for both); omitted knobs take the family's
// defaults (kong_family_knobs). count 0 is the unlimited range [start, 2^31).

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "envs/monster_kong/level_generator.h"
#include "envs/monster_kong/level_solver.h"

namespace shoal {

// Ids are int32 (the env's info "level" column); a range may not pass 2^31 - 1.
inline constexpr int64_t kKongMaxLevelId = (int64_t{1} << 31) - 1;

struct KongLevelRange {
  KongLevelKnobs knobs;
  int64_t start = 0;
  int64_t count = 0;  // 0: unlimited
  int64_t size() const { return count == 0 ? kKongMaxLevelId + 1 - start : count; }
};

// Parses a "levels" object; ConfigError naming the key, the value and what is allowed for an
// unknown key or family, a negative start or count, a range past 2^31 - 1, or knobs that leave
// no room (e.g. more floors than the rows hold).
KongLevelRange parse_kong_levels(const nlohmann::json& levels);
// The knobs' own checks (parse_kong_levels runs them); `what` prefixes the messages.
void kong_check_level_knobs(const KongLevelKnobs& k, const std::string& what);
// The range as a "levels" object with every knob spelled out.
nlohmann::json kong_levels_json(const KongLevelRange& r);

// The search bound of the solvability proof: winnable in at most this many agent steps at
// action repeat 4, below the reference episode cap of 500 (2,001 frames).
inline constexpr int32_t kKongLevelProofSteps = 200;

// A generated level, proven solvable.
struct KongLevel {
  KongMap map;
  uint32_t attempt = 0;        // the generator's attempt this level is (earlier ones redrawn)
  uint32_t unsolvable = 0;     // attempts before it that the search could not win
  int32_t solution_steps = 0;  // shortest win, agent steps at action repeat 4
};

// Level `id` of a family: the first attempt whose map the generator completes and the search
// (kong_solve, physics p at action repeat 4, kKongLevelProofSteps) wins. Results are cached per
// process (the same knobs, physics and id give the same level). ConfigError when 256 attempts
// find no solvable layout (knobs that leave no room for what they ask).
std::shared_ptr<const KongLevel> kong_level(const KongLevelKnobs& k, const KongParams& p,
                                            int64_t id);

// The attempt loop without the search: the first attempt the generator completes. Every level
// kong_level hands out comes from it, so the two agree whenever the first completed attempt is
// solvable (the tests check thousands of ids per family).
KongMap kong_unverified_level(const KongLevelKnobs& k, int64_t id);

}  // namespace shoal
