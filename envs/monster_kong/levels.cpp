#include "envs/monster_kong/levels.h"

#include <map>
#include <mutex>
#include <tuple>

#include "core/error.h"
#include "envs/monster_kong/env.h"

namespace shoal {
namespace {

constexpr const char* kWhat = "MonsterKong-v0: config key 'levels";
constexpr uint32_t kMaxAttempts = 256;

std::string key_name(const std::string& key) { return std::string(kWhat) + "." + key + "'"; }

int64_t int_value(const nlohmann::json& v, const std::string& key, int64_t lo, int64_t hi) {
  if (!v.is_number_integer() || v.get<int64_t>() < lo || v.get<int64_t>() > hi)
    throw ConfigError(key_name(key) + " = " + v.dump() + " must be an integer in [" +
                      std::to_string(lo) + ", " + std::to_string(hi) + "]");
  return v.get<int64_t>();
}

// A knob: one integer, or [lo, hi] with lo <= hi, each in [0, max].
KongKnob knob_value(const nlohmann::json& v, const std::string& key, int32_t max) {
  const std::string expected = " must be an integer or an [lo, hi] pair of integers in [0, " +
                               std::to_string(max) + "] with lo <= hi";
  const auto in_range = [&](const nlohmann::json& e) {
    return e.is_number_integer() && e.get<int64_t>() >= 0 && e.get<int64_t>() <= max;
  };
  if (in_range(v)) return {v.get<int32_t>(), v.get<int32_t>()};
  if (v.is_array() && v.size() == 2 && in_range(v[0]) && in_range(v[1]) &&
      v[0].get<int32_t>() <= v[1].get<int32_t>())
    return {v[0].get<int32_t>(), v[1].get<int32_t>()};
  throw ConfigError(key_name(key) + " = " + v.dump() + expected);
}

std::string range_text(const KongKnob& k) {
  return "[" + std::to_string(k.lo) + ", " + std::to_string(k.hi) + "]";
}

// The process-wide cache of proven levels, keyed by everything that shapes one.
using CacheKey = std::tuple<std::string, int64_t, std::string>;
std::mutex cache_mutex;
std::map<CacheKey, std::shared_ptr<const KongLevel>>& level_cache() {
  static std::map<CacheKey, std::shared_ptr<const KongLevel>> cache;
  return cache;
}

std::string physics_key(const KongParams& p) {
  const float f[] = {p.move_speed,  p.jump_speed,  p.gravity,     p.max_fall_speed,
                     p.climb_speed, p.ladder_push, p.land_offset, p.stomp_margin};
  std::string s(reinterpret_cast<const char*>(f), sizeof(f));
  const int32_t i[] = {p.probe_px, p.player_w, p.player_h, p.princess_w, p.princess_h};
  s.append(reinterpret_cast<const char*>(i), sizeof(i));
  return s;
}

}  // namespace

void kong_check_level_knobs(const KongLevelKnobs& k, const std::string& what) {
  if (k.family == "concepts") {
    for (uint64_t parity : {0, 1}) kong_check_level_knobs(kong_concept_knobs(k, parity), what);
    return;
  }
  const int32_t most = kong_max_floors(k.rows);
  if (k.floors.lo < 1 || k.floors.hi > most)
    throw ConfigError(what + ".floors' = " + range_text(k.floors) +
                      " leaves no room: " + std::to_string(k.rows) + " rows hold 1 to " +
                      std::to_string(most) + " floors (a floor every 4 rows)");
  if (k.family != "fire" && k.floors.hi > 1 && k.ladders.lo < 1)
    throw ConfigError(what + ".ladders' = " + range_text(k.ladders) +
                      " must start at 1 or more: " + "a " + k.family +
                      " level's princess is on the top floor, reached by ladders");
  if (k.family == "fire" && (k.ladders.hi > 0 || k.monsters.hi > 0))
    throw ConfigError(what + "' of family \"fire\" has ladders " + range_text(k.ladders) +
                      " and monsters " + range_text(k.monsters) +
                      "; the fire concept has neither (use " + "family \"target\")");
  // Each hazard, gap or ladder needs a few cells of its walking row to itself.
  const int32_t per_row = (k.cols - 2) / 4;
  if (k.ladders.hi > per_row || k.pits.hi + k.monsters.hi + k.gaps.hi > per_row * k.floors.hi + 1)
    throw ConfigError(what + "' knobs leave no room: ladders " + range_text(k.ladders) + ", gaps " +
                      range_text(k.gaps) + ", pits " + range_text(k.pits) + ", monsters " +
                      range_text(k.monsters) + " on " + std::to_string(k.cols) +
                      " columns and at most " + std::to_string(k.floors.hi) +
                      " floors (each takes about 4 columns of a floor)");
}

KongLevelRange parse_kong_levels(const nlohmann::json& levels) {
  if (!levels.is_object())
    throw ConfigError(std::string(kWhat) + "' = " + levels.dump() +
                      " must be an object such as {\"family\": \"target\", \"start\": 0, "
                      "\"count\": 1000}");
  std::string family = "target";
  if (levels.contains("family")) {
    const auto& f = levels["family"];
    bool known = f.is_string() && f == "concepts";
    for (const auto& name : kong_level_families()) known = known || (f.is_string() && f == name);
    if (!known)
      throw ConfigError(key_name("family") + " = " + f.dump() +
                        " must be one of \"target\", \"ladder\", \"fire\", \"concepts\"");
    family = f.get<std::string>();
  }
  KongLevelRange r;
  r.knobs = kong_family_knobs(family);
  KongLevelKnobs& k = r.knobs;
  for (const auto& [key, v] : levels.items()) {
    if (key == "family") continue;
    if (family == "concepts" && key != "start" && key != "count" && key != "rows" && key != "cols")
      throw ConfigError(
          key_name(key) +
          " is not a knob of family \"concepts\" (its ladder and "
          "fire levels keep their families' knobs); valid keys: family, start, count, "
          "rows, cols");
    if (key == "start") {
      r.start = int_value(v, key, 0, kKongMaxLevelId);
    } else if (key == "count") {
      r.count = int_value(v, key, 0, kKongMaxLevelId + 1);
    } else if (key == "rows") {
      k.rows = static_cast<int32_t>(int_value(v, key, 6, 64));
    } else if (key == "cols") {
      k.cols = static_cast<int32_t>(int_value(v, key, 8, 64));
    } else if (key == "floors") {
      k.floors = knob_value(v, key, 16);
    } else if (key == "ladders") {
      k.ladders = knob_value(v, key, 16);
    } else if (key == "gaps") {
      k.gaps = knob_value(v, key, 32);
    } else if (key == "pits") {
      k.pits = knob_value(v, key, 32);
    } else if (key == "monsters") {
      k.monsters = knob_value(v, key, 32);
    } else {
      throw ConfigError(std::string(kWhat) + "' has unknown key '" + key +
                        "'; valid keys: family, start, count, rows, cols, floors, ladders, gaps, "
                        "pits, monsters");
    }
  }
  if (r.count > 0 && r.start + r.count - 1 > kKongMaxLevelId)
    throw ConfigError(std::string(kWhat) + "': start " + std::to_string(r.start) + " + count " +
                      std::to_string(r.count) + " passes the last level id " +
                      std::to_string(kKongMaxLevelId));
  kong_check_level_knobs(k, kWhat);
  return r;
}

nlohmann::json kong_levels_json(const KongLevelRange& r) {
  const auto pair = [](const KongKnob& k) { return nlohmann::json::array({k.lo, k.hi}); };
  return {{"family", r.knobs.family},
          {"start", r.start},
          {"count", r.count},
          {"rows", r.knobs.rows},
          {"cols", r.knobs.cols},
          {"floors", pair(r.knobs.floors)},
          {"ladders", pair(r.knobs.ladders)},
          {"gaps", pair(r.knobs.gaps)},
          {"pits", pair(r.knobs.pits)},
          {"monsters", pair(r.knobs.monsters)}};
}

KongMap kong_unverified_level(const KongLevelKnobs& k, int64_t id) {
  KongMap map;
  for (uint32_t a = 0; a < kMaxAttempts; ++a)
    if (kong_generate_attempt(k, static_cast<uint64_t>(id), a, map)) return map;
  throw ConfigError(std::string(kWhat) + "' knobs leave no room: " + k.family + " level " +
                    std::to_string(id) + " found no layout in " + std::to_string(kMaxAttempts) +
                    " attempts");
}

std::shared_ptr<const KongLevel> kong_level(const KongLevelKnobs& k, const KongParams& params,
                                            int64_t id) {
  const CacheKey key{kong_levels_json({k, 0, 0}).dump(), id, physics_key(params)};
  {
    const std::lock_guard<std::mutex> lock(cache_mutex);
    const auto it = level_cache().find(key);
    if (it != level_cache().end()) return it->second;
  }
  KongParams p = params;
  p.action_repeat = 4;
  auto level = std::make_shared<KongLevel>();
  bool found = false;
  for (uint32_t a = 0; a < kMaxAttempts && !found; ++a) {
    if (!kong_generate_attempt(k, static_cast<uint64_t>(id), a, level->map)) continue;
    const KongLayout layout = build_kong_layout(level->map, false);
    const KongSolution s = kong_solve(layout, p, {kKongLevelProofSteps, 400000});
    if (!s.solved) {
      ++level->unsolvable;
      continue;
    }
    level->attempt = a;
    level->solution_steps = static_cast<int32_t>(s.actions.size());
    found = true;
  }
  if (!found)
    throw ConfigError(std::string(kWhat) + "' knobs leave no room: " + k.family + " level " +
                      std::to_string(id) + " found no solvable layout in " +
                      std::to_string(kMaxAttempts) + " attempts");
  const std::lock_guard<std::mutex> lock(cache_mutex);
  return level_cache().emplace(key, std::move(level)).first->second;
}

}  // namespace shoal
