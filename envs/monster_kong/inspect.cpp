#include "envs/monster_kong/inspect.h"

#include <algorithm>
#include <cmath>

#include "batch_envs/vector_env.h"
#include "core/error.h"
#include "envs/monster_kong/env.h"
#include "envs/monster_kong/level_solver.h"

namespace shoal {
namespace {

const VectorEnv<MonsterKongEnv>& kong_batch(const BatchEnv& env) {
  const auto* k = dynamic_cast<const VectorEnv<MonsterKongEnv>*>(&env);
  if (k == nullptr)
    throw InvalidArgument("a Monster Kong inspection of a " + env.spec().id +
                          " batch; expected MonsterKong-v0");
  return *k;
}

}  // namespace

std::unique_ptr<BatchEnv> make_kong_replay(const std::string& map, nlohmann::json config,
                                           uint64_t seed) {
  if (!config.is_object()) config = nlohmann::json::object();
  if (map.empty() && !config.contains("levels"))
    throw InvalidArgument(
        "MonsterKong-v0 needs --map FILE or a level range in --config "
        "('{\"levels\": {\"family\": \"target\", \"start\": 7}}')");
  if (config.contains("levels") && !map.empty())
    throw InvalidArgument("MonsterKong-v0: give --map FILE or a level range in --config, not both");
  // A level range replays its first level.
  if (map.empty())
    config["levels"]["count"] = 1;
  else
    config["maps"] = {map};
  config["action_repeat"] = 1;
  config["obs"] = "grid";
  auto env = make_monster_kong(config, 1, AutoresetMode::Disabled);
  env->reset(seed);
  return env;
}

nlohmann::json kong_physics_record(const BatchEnv& env, int64_t i) {
  const auto& k = kong_batch(env);
  const KongParams& p = k.model().params;
  const MonsterKongState& s = k.state();
  return {{"x", kong_box_origin(s.x[i], p.player_w)},
          {"y", kong_box_origin(s.y[i], p.player_h)},
          {"cx", s.x[i]},
          {"cy", s.y[i]},
          {"vy", s.speed[i]},
          {"jumping", s.jumping[i] != 0},
          {"on_ladder", s.on_ladder[i] != 0}};
}

const char* kong_cause_name(int32_t cause) {
  switch (cause) {
    case kKongWin:
      return "win";
    case kKongBurnt:
      return "fire";
    case kKongCaught:
      return "monster";
    default:
      return nullptr;
  }
}

KongPictures kong_pictures(const BatchEnv& env, int64_t i) {
  const auto& k = kong_batch(env);
  const MonsterKongModel& m = k.model();
  const MonsterKongState& s = k.state();
  const KongLayout& l = m.layouts[s.layout[i]];
  const int32_t w = kong_screen_width(m.cols), h = kong_screen_height(m.rows);
  const KongSampler sampler(42, w, h);
  KongPictures out{Image(w, h, 3), Image(42, 42, 1)};
  kong_render_rgb(l, m.params, s.body(i), out.rgb.pixels.data());
  const auto bg = kong_background(l, sampler);
  kong_render_gray(l, m.params, sampler, bg.data(), s.body(i), out.gray.pixels.data());
  return out;
}

Image kong_level_sheet(nlohmann::json config, int32_t n, int64_t& first_id) {
  constexpr int32_t kGap = 4;
  config["levels"]["count"] = n;
  config["obs"] = "grid";
  auto env = make_monster_kong(config, 1, AutoresetMode::Disabled);
  const MonsterKongModel& m = kong_batch(*env).model();
  first_id = m.level_start;
  const int32_t w = kong_screen_width(m.cols), h = kong_screen_height(m.rows);
  const int32_t per_row = static_cast<int32_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  const int32_t rows = (n + per_row - 1) / per_row, cw = w / 2, ch = h / 2;
  Image sheet(per_row * cw + (per_row + 1) * kGap, rows * ch + (rows + 1) * kGap, 3, 255);
  Image frame(w, h, 3);
  for (int32_t k = 0; k < n; ++k) {
    const KongLayout& l = m.layouts[2 * k];
    const KongBody b = kong_start_body(l, m.params);
    kong_render_rgb(l, m.params, b, frame.pixels.data());
    const int32_t x0 = kGap + (k % per_row) * (cw + kGap), y0 = kGap + (k / per_row) * (ch + kGap);
    // 2 x 2 box filter.
    for (int32_t y = 0; y < ch; ++y)
      for (int32_t x = 0; x < cw; ++x)
        for (int32_t c = 0; c < 3; ++c) {
          const int sum = frame.at(2 * x, 2 * y)[c] + frame.at(2 * x + 1, 2 * y)[c] +
                          frame.at(2 * x, 2 * y + 1)[c] + frame.at(2 * x + 1, 2 * y + 1)[c];
          sheet.at(x0 + x, y0 + y)[c] = static_cast<uint8_t>((sum + 2) / 4);
        }
  }
  return sheet;
}

}  // namespace shoal
