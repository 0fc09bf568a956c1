#pragma once
// "MonsterKong-v0": the map-based Monster Kong of docs/monster_kong.md as a batch env.
//
// Actions: 0 left, 1 right, 2 jump, 3 up, 4 down, 5 stay; each is held for `action_repeat`
// frames and the rewards of those frames are summed. Reward: `win_reward` when the player
// touches the princess, `death_reward` when fire or a monster kills it; both end the episode (one
// life). A batch holds a set of maps; each episode draws its map (uniformly, or by
// `map_weights`), and with the switches on a random start on the bottom level (RPP), a swap of
// player and princess (SPR) and a mirror image (FM). Info "map": the map index of the episode;
// "cause": how it ended (KongCause: 0 running / time limit, 1 win, 2 fire, 3 monster); "level":
// the generated level's id with a level range ("levels", envs/monster_kong/levels.h), else -1.

#include <memory>
#include <nlohmann/json.hpp>

#include "batch_envs/batch_env.h"
#include "envs/monster_kong/batch.h"
#include "envs/monster_kong/map_file.h"

namespace shoal {

// The cell probe of env i: its layout with the monsters alive and the princess where the map
// puts her, the player at each empty cell's centre.
void kong_probe_cells(const MonsterKongModel& m, const MonsterKongState& s, int64_t i,
                      CellProbe& out);

struct MonsterKongEnv {
  using Model = MonsterKongModel;
  using State = MonsterKongState;

  static void reset(const Model& m, State& s, int64_t i, CounterRng& rng) {
    monster_kong_reset(m, s, i, rng);
  }
  static void clear_stats(State&, int64_t) {}
  struct Stepper {
    Stepper(const Model& m, State& s) : kernel(m, s) {}
    [[gnu::always_inline]] StepResult step(int64_t i, int32_t a, CounterRng& rng) const {
      return kernel.step(i, a, static_cast<int32_t>(rng.step()));
    }
    void step_block(int64_t begin, int64_t end, const int32_t* actions, const int32_t* steps_before,
                    StepResult* out) const {
      kernel.step_block(begin, end, actions, steps_before, out);
    }
    MonsterKongStepper kernel;
  };
  static const std::byte* observation(const State& s) {
    return reinterpret_cast<const std::byte*>(s.obs.data());
  }
  static const int32_t* info(const State& s, std::size_t key) {
    return key == 0 ? s.map.data() : key == 1 ? s.cause.data() : s.level.data();
  }
  template <class F>
  static void columns(State& s, F&& f) {
#define SHOAL_KONG_VISIT(type, name) f(#name, s.name);
    SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_VISIT)
    SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_VISIT)
#undef SHOAL_KONG_VISIT
    f("layout", s.layout);
    f("map", s.map);
    f("cause", s.cause);
    f("level", s.level);
    f("mirror", s.mirror);
    f("obs", s.obs);
    f("hist_left", s.hist_left);
    f("hist_top", s.hist_top);
    f("hist_alive", s.hist_alive);
  }
  static void probe_cells(const Model& m, const State& s, int64_t i, CellProbe& out) {
    kong_probe_cells(m, s, i, out);
  }
  // An unlimited level range keeps each env's level in the model: rebuild it from the columns.
  static void after_load(const Model& m, State& s) {
    if (!m.make_level) return;
    for (int64_t i = 0; i < static_cast<int64_t>(s.level.size()); ++i)
      kong_build_env_level(m, i, s.level[i], s.mirror[i] != 0);
  }
};

// The effective config: the preset's defaults ("reference", the default, or "ple") merged with
// the user's keys. See docs/monster_kong.md for every key.
EnvSpec monster_kong_spec(const nlohmann::json& user_config);

// The physics constants of a merged config.
KongParams kong_params_from_config(const nlohmann::json& config);

// One map as the kernel sees it; `mirror` flips it left to right (FM). FileError if the map has
// more than 32 monsters.
KongLayout build_kong_layout(const KongMap& map, bool mirror);

// The most levels a batch keeps (each costs about 12 KB of layouts and backgrounds).
inline constexpr int64_t kKongMaxLevelSet = 65536;

// The model of a merged config (loads its maps, or generates its levels). ConfigError / FileError
// on bad values or maps. An unlimited level range ("levels.count" 0) keeps one layout per env:
// num_envs of them.
MonsterKongModel build_monster_kong_model(const EnvSpec& spec, int64_t num_envs = 1);

std::unique_ptr<BatchEnv> make_monster_kong(const nlohmann::json& user_config, int64_t num_envs,
                                            AutoresetMode mode);

}  // namespace shoal
