#include "envs/monster_kong/env.h"

#include <algorithm>
#include <cmath>

#include "batch_envs/config.h"
#include "batch_envs/vector_env.h"
#include "core/error.h"
#include "core/parallel_for.h"
#include "envs/monster_kong/levels.h"
#include "io/text_file.h"

namespace shoal {
namespace {

constexpr const char* kId = "MonsterKong-v0";

// Defaults of a preset. "reference" is the map-based game of Dubey et al. ("Investigating Human
// Priors for Playing Video Games", 2018) whose frame semantics docs/monster_kong.md describes,
// including its limit of 2,001 frames per episode; "ple" changes the constants PLE's
// MonsterKong uses (its fireballs, coins and lives are not part of this env) and has no frame
// limit.
nlohmann::json defaults(const std::string& preset) {
  nlohmann::json d = {{"preset", "reference"},
                      {"maps", nlohmann::json::array({"monster_kong/target.csv"})},
                      {"map_weights", nlohmann::json::array()},
                      {"levels", nlohmann::json::object()},
                      {"obs", "pixels"},
                      {"obs_size", 42},
                      {"camera", "map"},
                      {"frame_stack", 4},
                      {"action_repeat", 4},
                      {"max_episode_frames", 2001},
                      {"win_reward", 1.0},
                      {"death_reward", 0.0},
                      {"rpp", false},
                      {"spr", false},
                      {"fm", false},
                      {"move_speed", 7.0},
                      {"jump_speed", 7.0},
                      {"gravity", 1.0},
                      {"max_fall_speed", 8.0},
                      {"climb_speed", 3.5},
                      {"ladder_push", 3.0},
                      {"land_offset", 16.0},
                      {"stomp_margin", 7.0},
                      {"probe_px", 2},
                      {"player_width", 15},
                      {"player_height", 15},
                      {"princess_width", 18},
                      {"princess_height", 23}};
  if (preset == "ple") {
    d["preset"] = "ple";
    d["move_speed"] = 5.0;
    d["gravity"] = 0.85;
    d["climb_speed"] = 2.5;
    d["max_episode_frames"] = 0;
  }
  return d;
}

KongObs obs_kind(const std::string& name) {
  if (name == "grid") return KongObs::Grid;
  if (name == "symbolic") return KongObs::Symbolic;
  if (name == "pixels") return KongObs::Pixels;
  if (name == "rgb") return KongObs::Rgb;
  throw ConfigError(std::string(kId) + ": config key 'obs' = \"" + name +
                    "\" must be one of \"pixels\", \"grid\", \"symbolic\", \"rgb\"");
}

// config_positive, as the kernel's float.
float positive_float(const nlohmann::json& config, const char* key) {
  return static_cast<float>(config_positive(kId, config, key));
}

}  // namespace

EnvSpec monster_kong_spec(const nlohmann::json& user_config) {
  std::string preset = "reference";
  if (user_config.is_object() && user_config.contains("preset")) {
    if (!user_config["preset"].is_string() ||
        (user_config["preset"] != "reference" && user_config["preset"] != "ple"))
      throw ConfigError(std::string(kId) + ": config key 'preset' = " +
                        user_config["preset"].dump() + " must be \"reference\" or \"ple\"");
    preset = user_config["preset"].get<std::string>();
  }
  // A level range replaces the map set; both at once would leave one of them unused.
  if (user_config.is_object() && user_config.contains("levels") && user_config.contains("maps") &&
      !(user_config["levels"].is_object() && user_config["levels"].empty()))
    throw ConfigError(std::string(kId) +
                      ": config keys 'levels' and 'maps' are both given; a batch plays either a "
                      "level range or a map set");
  EnvSpec spec = common_env_spec(kId, defaults(preset), 2000, user_config);
  // The frame limit ends an episode on the agent step that plays frame max_episode_frames, step
  // ceil(frames / action_repeat): 501 for the reference preset's 2,001 frames at repeat 4, before
  // max_episode_steps (2,000) would. The spec reports the limit that applies, so that a client
  // reading it (as Gymnasium's TimeLimit semantics do, to bootstrap time-outs) gets the step
  // truncation happens on; the runner then truncates on that step too, which changes nothing
  // but `truncated` on a win or death in an earlier frame of that last step (docs/monster_kong.md).
  const int64_t frames = config_int(kId, spec.config, "max_episode_frames", 0, 1 << 30);
  const int64_t repeat = config_int(kId, spec.config, "action_repeat", 1, 64);
  if (frames > 0)
    spec.max_episode_steps = static_cast<int32_t>(
        std::min<int64_t>(spec.max_episode_steps, (frames + repeat - 1) / repeat));
  // In KongAction order.
  set_discrete_actions(spec, {"left", "right", "jump", "up", "down", "stay"});
  spec.info_keys = {"map", "cause", "level"};
  // The observation's shape needs the maps; make_monster_kong fills it in.
  return spec;
}

KongParams kong_params_from_config(const nlohmann::json& c) {
  KongParams p;
  p.move_speed = positive_float(c, "move_speed");
  p.jump_speed = positive_float(c, "jump_speed");
  p.gravity = positive_float(c, "gravity");
  p.max_fall_speed = positive_float(c, "max_fall_speed");
  p.climb_speed = positive_float(c, "climb_speed");
  p.ladder_push = static_cast<float>(config_double(kId, c, "ladder_push"));
  p.land_offset = positive_float(c, "land_offset");
  p.stomp_margin = static_cast<float>(config_double(kId, c, "stomp_margin"));
  p.probe_px = static_cast<int32_t>(config_int(kId, c, "probe_px", 1, kKongCell));
  // Box sizes up to four cells; the kernel visits every cell a box covers.
  p.player_w = static_cast<int32_t>(config_int(kId, c, "player_width", 1, 4 * kKongCell));
  p.player_h = static_cast<int32_t>(config_int(kId, c, "player_height", 1, 4 * kKongCell));
  p.princess_w = static_cast<int32_t>(config_int(kId, c, "princess_width", 1, 4 * kKongCell));
  p.princess_h = static_cast<int32_t>(config_int(kId, c, "princess_height", 1, 4 * kKongCell));
  p.win_reward = static_cast<float>(config_double(kId, c, "win_reward"));
  p.death_reward = static_cast<float>(config_double(kId, c, "death_reward"));
  p.action_repeat = static_cast<int32_t>(config_int(kId, c, "action_repeat", 1, 64));
  p.max_frames = static_cast<int32_t>(config_int(kId, c, "max_episode_frames", 0, 1 << 30));
  return p;
}

KongLayout build_kong_layout(const KongMap& map, bool mirror) {
  KongLayout l;
  l.rows = map.rows;
  l.cols = map.cols;
  l.codes.resize(static_cast<std::size_t>(map.rows) * map.cols);
  for (int32_t r = 0; r < map.rows; ++r)
    for (int32_t c = 0; c < map.cols; ++c)
      l.codes[r * map.cols + c] = map.at(r, mirror ? map.cols - 1 - c : c);

  // Flag grid with one empty cell of padding all round; monsters numbered in row-major order.
  const int32_t stride = map.cols + 2;
  l.flags.assign(static_cast<std::size_t>(map.rows + 2) * stride, 0);
  l.monster_index.assign(l.flags.size(), -1);
  for (int32_t r = 0; r < map.rows; ++r)
    for (int32_t c = 0; c < map.cols; ++c) {
      const int32_t cell = r * map.cols + c;
      const uint8_t code = l.codes[cell];
      uint8_t f = 0;
      if (kong_is_wall_code(code)) f = kKongWallBit;
      if (code == kKongLadder) f = kKongLadderBit;
      if (code == kKongFire) f = kKongFireBit;
      if (code == kKongMonster) {
        f = kKongMonsterBit;
        if (l.monster_cells.size() == 32)
          throw FileError(map.source + ": more than 32 monsters; at most 32 are supported");
        l.monster_index[(r + 1) * stride + c + 1] = static_cast<int8_t>(l.monster_cells.size());
        l.monster_cells.push_back(cell);
      }
      if (code == kKongPlayer) l.player_cell = cell;
      if (code == kKongPrincess) l.princess_cell = cell;
      l.flags[(r + 1) * stride + c + 1] = f;
    }

  kong_build_lookup(l);

  // RPP candidates: the start and every free cell of its row standing on a wall.
  const int32_t row = l.player_cell / l.cols;
  for (int32_t c = 0; c < l.cols; ++c) {
    const int32_t cell = row * l.cols + c;
    const bool free = l.codes[cell] == kKongEmpty || l.codes[cell] == kKongPlayer;
    const bool floor = row + 1 < l.rows && kong_is_wall_code(l.codes[cell + l.cols]);
    if (cell == l.player_cell || (free && floor)) l.start_cells.push_back(cell);
  }
  return l;
}

namespace {

// The map set: all maps of one size, each mirrored too (layouts 2 k and 2 k + 1).
void load_map_set(const nlohmann::json& names, MonsterKongModel& m) {
  if (names.empty()) throw ConfigError(std::string(kId) + ": config key 'maps' is empty");
  const KongMapCheck check{m.params.player_w, m.params.player_h};
  for (const auto& name : names) {
    if (!name.is_string())
      throw ConfigError(std::string(kId) + ": config key 'maps' holds " + name.dump() +
                        "; expected map file names");
    const KongMap map = load_kong_map(find_map_file(name.get<std::string>()), check);
    if (m.layouts.empty()) {
      m.rows = map.rows;
      m.cols = map.cols;
    } else if (map.rows != m.rows || map.cols != m.cols) {
      throw ConfigError(std::string(kId) + ": map " + map.source + " is " +
                        std::to_string(map.rows) + "x" + std::to_string(map.cols) +
                        " but the first map of the set is " + std::to_string(m.rows) + "x" +
                        std::to_string(m.cols) + "; a set needs one size");
    }
    if (map.rows > 255 || map.cols > 255)
      throw ConfigError(std::string(kId) + ": map " + map.source + " is " +
                        std::to_string(map.rows) + "x" + std::to_string(map.cols) +
                        "; at most 255 x 255 is supported");
    m.layouts.push_back(build_kong_layout(map, false));
    m.layouts.push_back(build_kong_layout(map, true));
  }
}

// An unlimited level range: one layout per env, each placeholder level `start` until the env's
// first reset draws its own. Levels are the generator's first completed attempt
// (kong_unverified_level): proving each by search at every reset would cost milliseconds; the
// level tests prove the first attempts of thousands of ids per family instead.
//
// Knobs that leave no room are found here: the range's first 64 ids must generate (a
// ConfigError otherwise). An id past them that still finds no layout in the generator's attempts
// plays level `start` instead (a reset cannot throw), as the docs say.
void load_unlimited_range(const KongLevelRange& r, int64_t num_envs, MonsterKongModel& m) {
  const KongLevelKnobs knobs = r.knobs;
  const KongMap first = kong_unverified_level(knobs, r.start);
  for (int64_t id = r.start + 1; id < std::min(r.start + 64, r.start + r.size()); ++id)
    kong_unverified_level(knobs, id);
  m.make_level = [knobs, first](int64_t id, bool mirror, KongLayout& out) {
    try {
      out = build_kong_layout(kong_unverified_level(knobs, id), mirror);
    } catch (const Error&) {
      out = build_kong_layout(first, mirror);
    }
  };
  m.level_count = r.size();
  m.level_start = static_cast<int32_t>(r.start);
  m.rows = knobs.rows;
  m.cols = knobs.cols;
  m.layouts.assign(static_cast<std::size_t>(std::max<int64_t>(1, num_envs)),
                   build_kong_layout(first, false));
}

// Map draw thresholds from the weights of n maps (uniform when none are given).
std::vector<uint64_t> map_draw_cdf(const nlohmann::json& weights, std::size_t n) {
  if (!weights.empty() && weights.size() != n)
    throw ConfigError(std::string(kId) + ": config key 'map_weights' has " +
                      std::to_string(weights.size()) + " entries for " + std::to_string(n) +
                      " maps");
  std::vector<double> w(n, 1.0);
  double total = 0;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    if (!weights[k].is_number() || !(weights[k].get<double>() >= 0))
      throw ConfigError(std::string(kId) + ": config key 'map_weights' entry " + std::to_string(k) +
                        " = " + weights[k].dump() + " must be a non-negative number");
    w[k] = weights[k].get<double>();
  }
  for (double v : w) total += v;
  if (!std::isfinite(total))
    throw ConfigError(std::string(kId) +
                      ": config key 'map_weights' sums to infinity; the weights need a finite "
                      "sum");
  if (!(total > 0))
    throw ConfigError(std::string(kId) +
                      ": config key 'map_weights' sums to 0; at least one "
                      "map needs a positive weight");
  std::vector<uint64_t> cdf;
  double acc = 0;
  for (std::size_t k = 0; k < n; ++k) {
    acc += w[k];
    cdf.push_back(k + 1 == n ? uint64_t{1} << 32
                             : static_cast<uint64_t>(std::llround(acc / total * 4294967296.0)));
  }
  return cdf;
}

// A finite level range, every level generated and proven solvable here (kong_level), on two
// threads; the layouts are those of a map set of its levels in id order.
void load_level_range(const KongLevelRange& r, MonsterKongModel& m) {
  if (r.count > kKongMaxLevelSet)
    throw ConfigError(
        std::string(kId) + ": config key 'levels.count' = " + std::to_string(r.count) +
        " is above the " + std::to_string(kKongMaxLevelSet) + " levels a batch keeps");
  std::vector<std::shared_ptr<const KongLevel>> levels(static_cast<std::size_t>(r.count));
  std::vector<std::string> errors(levels.size());
  parallel_for(r.count, ParallelConfig{2, 0, false}, [&](int64_t begin, int64_t end) {
    for (int64_t k = begin; k < end; ++k) {
      try {
        levels[k] = kong_level(r.knobs, m.params, r.start + k);
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
    }
  });
  for (const auto& e : errors)
    if (!e.empty()) throw ConfigError(e);
  m.rows = r.knobs.rows;
  m.cols = r.knobs.cols;
  m.level_start = static_cast<int32_t>(r.start);
  for (const auto& level : levels) {
    m.layouts.push_back(build_kong_layout(level->map, false));
    m.layouts.push_back(build_kong_layout(level->map, true));
  }
  m.map_cdf = map_draw_cdf(nlohmann::json::array(), levels.size());
}

}  // namespace

MonsterKongModel build_monster_kong_model(const EnvSpec& spec, int64_t num_envs) {
  const auto& c = spec.config;
  MonsterKongModel m;
  m.params = kong_params_from_config(c);
  m.obs = obs_kind(config_string(kId, c, "obs"));
  m.frame_stack = static_cast<int32_t>(config_int(kId, c, "frame_stack", 1, 16));
  m.rpp = c.at("rpp").get<bool>();
  m.spr = c.at("spr").get<bool>();
  m.fm = c.at("fm").get<bool>();
  if (c.at("levels").is_object() && !c.at("levels").empty()) {
    if (!c.at("map_weights").empty())
      throw ConfigError(std::string(kId) +
                        ": config key 'map_weights' needs a map set; a level range draws its "
                        "levels uniformly");
    const KongLevelRange range = parse_kong_levels(c.at("levels"));
    if (range.count == 0)
      load_unlimited_range(range, num_envs, m);
    else
      load_level_range(range, m);
  } else {
    load_map_set(c.at("maps"), m);
    m.map_cdf = map_draw_cdf(c.at("map_weights"), c.at("maps").size());
  }
  m.span = kong_span_table(m.layouts);

  // Pixel observations: the sampler and, for the whole-screen view, one static background per
  // layout (the player camera's background moves with the player: envs/monster_kong/camera.h).
  const std::string camera = config_string(kId, c, "camera");
  if (camera != "map" && camera != "player")
    throw ConfigError(std::string(kId) + ": config key 'camera' = \"" + camera +
                      "\" must be \"map\" (the whole screen) or \"player\" (a window centred on "
                      "the player)");
  if (camera == "player" && m.obs != KongObs::Pixels)
    throw ConfigError(std::string(kId) +
                      ": config key 'camera' = \"player\" needs \"obs\": \"pixels\" (obs is \"" +
                      config_string(kId, c, "obs") + "\")");
  if (m.obs == KongObs::Pixels) {
    const auto size = static_cast<int32_t>(config_int(kId, c, "obs_size", 8, 256));
    m.player_camera = camera == "player";
    if (m.player_camera) {
      m.sampler = kong_camera_sampler(size, m.rows, m.cols);
    } else {
      m.sampler = KongSampler(size, kong_screen_width(m.cols), kong_screen_height(m.rows));
      for (const auto& l : m.layouts) m.backgrounds.push_back(kong_background(l, m.sampler));
    }
  }
  return m;
}

std::unique_ptr<BatchEnv> make_monster_kong(const nlohmann::json& user_config, int64_t num_envs,
                                            AutoresetMode mode) {
  EnvSpec spec = monster_kong_spec(user_config);
  auto model = build_monster_kong_model(spec, num_envs);
  spec.grid_rows = model.rows;
  spec.grid_cols = model.cols;

  // Observation shape and the bytes one agent step moves (runner 27 B; state 26 B read and
  // written + layout 4 B; the observation bytes touched).
  double obs_bytes = 0;
  switch (model.obs) {
    case KongObs::Grid:
      spec.observation = {"grid",
                          DType::UInt8,
                          {model.rows * model.cols + 2},
                          0,
                          static_cast<double>(std::max({21, model.rows - 1, model.cols - 1}))};
      obs_bytes = 2;
      break;
    case KongObs::Symbolic:
      // The codes as grid; the tail's offsets and speed span more values than the codes.
      spec.observation = {
          "symbolic", DType::UInt8, {model.rows * model.cols + kKongSymbolicTail}, 0, 255};
      obs_bytes = kKongSymbolicTail;
      break;
    case KongObs::Pixels: {
      const int64_t s = model.sampler.size;
      spec.observation = {"pixels", DType::UInt8, {model.frame_stack, s, s}, 0, 255};
      // The whole stack is written with streaming stores and never read; the history of the
      // older frames (12 B each) is read and written.
      obs_bytes =
          static_cast<double>(s * s * model.frame_stack) + 2.0 * 12 * (model.frame_stack - 1);
      break;
    }
    case KongObs::Rgb: {
      const int64_t w = kong_screen_width(model.cols), h = kong_screen_height(model.rows);
      spec.observation = {"rgb", DType::UInt8, {h, w, 3}, 0, 255};
      obs_bytes = static_cast<double>(w * h * 3);
      break;
    }
  }
  spec.bytes_per_step = 27 + 52 + 4 + obs_bytes;
  return std::make_unique<VectorEnv<MonsterKongEnv>>(std::move(spec), num_envs, mode,
                                                     std::move(model));
}

}  // namespace shoal
