// `shoal render MonsterKong-v0 --map FILE --actions SCRIPT --out FILE.png`: replays the script
// one action per frame and draws a strip of full-resolution RGB frames (evenly spaced over the
// episode, first and last included) above the 42 x 42 grayscale observation of each, scaled up.
// With --gif every frame is written as FILE_0000.png, FILE_0001.png, ... With a level range in
// --config and no --map or --actions: a contact sheet of --num-envs generated levels.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "apps/monster_kong_cli.h"
#include "apps/render.h"
#include "batch_envs/monster_kong_env.h"
#include "batch_envs/vector_env.h"
#include "envs/monster_kong/level_solver.h"
#include "io/png.h"
#include "kernels/error.h"

namespace shoal::cli {
namespace {

constexpr int kGap = 4, kObsScale = 3;

struct Frame {
  Image rgb;
  std::vector<uint8_t> gray;
};

}  // namespace

std::vector<int32_t> parse_kong_actions(const std::string& script) {
  static const char* kNames[kKongNumActions] = {"left", "right", "jump", "up", "down", "stay"};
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
    int32_t action = -1;
    for (int32_t a = 0; a < kKongNumActions; ++a)
      if (name == kNames[a]) action = a;
    if (action < 0)
      throw InvalidArgument("--actions item '" + item +
                            "': unknown action; expected left, right, jump, up, down or stay "
                            "(optionally name*N)");
    out.insert(out.end(), static_cast<std::size_t>(count), action);
    pos = comma + 1;
  }
  return out;
}

std::unique_ptr<BatchEnv> make_kong_replay(const std::string& map, nlohmann::json config,
                                           uint64_t seed) {
  if (!config.is_object()) config = nlohmann::json::object();
  const bool levels = config.contains("levels") && !map.empty();
  if (map.empty() && !config.contains("levels"))
    throw InvalidArgument(
        "MonsterKong-v0 needs --map FILE or a level range in --config "
        "('{\"levels\": {\"family\": \"target\", \"start\": 7}}')");
  if (levels)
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

namespace {

// A contact sheet of the first --num-envs levels of the config's level range: each level's start
// frame at half resolution, in rows of ceil(sqrt(n)), reading order by id.
void render_level_sheet(const RenderArgs& args) {
  nlohmann::json config = args.config;
  const auto n = static_cast<int32_t>(std::clamp<int64_t>(args.num_envs, 1, 1024));
  config["levels"]["count"] = n;
  config["obs"] = "grid";
  auto env = make_monster_kong(config, 1, AutoresetMode::Disabled);
  const auto& m = dynamic_cast<const VectorEnv<MonsterKongEnv>&>(*env).model();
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
  write_png(args.out, sheet);
  std::printf("contact sheet of %d levels from id %d\n", n, m.level_start);
}

}  // namespace

void render_monster_kong(const RenderArgs& args) {
  if (args.map.empty() && args.config.is_object() && args.config.contains("levels") &&
      args.actions.empty()) {
    render_level_sheet(args);
    return;
  }
  auto env = make_kong_replay(args.map, args.config, args.seed);
  const auto& venv = dynamic_cast<const VectorEnv<MonsterKongEnv>&>(*env);
  const auto& m = venv.model();
  const auto actions = parse_kong_actions(args.actions.empty() ? "stay" : args.actions);
  const int32_t w = kong_screen_width(m.cols), h = kong_screen_height(m.rows);
  const KongSampler sampler(42, w, h);

  // Every frame of the replay, from the reset to the end of the episode or the script.
  std::vector<Frame> frames;
  const auto snap = [&] {
    const auto& s = venv.state();
    const KongLayout& l = m.layouts[s.layout[0]];
    Frame f{Image(w, h, 3), std::vector<uint8_t>(42 * 42)};
    kong_render_rgb(l, m.params, s.body(0), f.rgb.pixels.data());
    const auto bg = kong_background(l, sampler);
    kong_render_gray(l, m.params, sampler, bg.data(), s.body(0), f.gray.data());
    frames.push_back(std::move(f));
  };
  snap();
  for (int32_t a : actions) {
    env->step(std::vector<int32_t>{a});
    snap();
    if (env->terminated()[0] || env->truncated()[0]) break;
  }

  if (args.gif) {
    // Numbered PNGs of every frame (assemble with any GIF tool).
    const std::filesystem::path out(args.out);
    const auto stem = (out.parent_path() / out.stem()).string();
    for (std::size_t k = 0; k < frames.size(); ++k) {
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, "_%04zu.png", k);
      write_png(stem + suffix, frames[k].rgb);
    }
    return;
  }

  // The strip: `steps` frames evenly spaced, observations scaled up underneath.
  const int32_t n = std::max<int32_t>(1, std::min<int32_t>(args.steps, frames.size()));
  const int32_t obs_h = 42 * kObsScale;
  Image strip(n * w + (n + 1) * kGap, h + obs_h + 3 * kGap, 3, 255);
  for (int32_t k = 0; k < n; ++k) {
    const std::size_t idx = n == 1 ? frames.size() - 1 : k * (frames.size() - 1) / (n - 1);
    const Frame& f = frames[idx];
    const int32_t x0 = kGap + k * (w + kGap);
    for (int32_t y = 0; y < h; ++y) std::copy_n(f.rgb.at(0, y), 3 * w, strip.at(x0, kGap + y));
    for (int32_t y = 0; y < obs_h; ++y)
      for (int32_t x = 0; x < 42 * kObsScale; ++x) {
        const uint8_t g = f.gray[(y / kObsScale) * 42 + x / kObsScale];
        uint8_t* p = strip.at(x0 + x, 2 * kGap + h + y);
        p[0] = p[1] = p[2] = g;
      }
  }
  write_png(args.out, strip);
  std::printf("%zu frames replayed; strip of %d frames\n", frames.size() - 1, n);
}

}  // namespace shoal::cli
