// `shoal render MonsterKong-v0 --map FILE --actions SCRIPT --out FILE.png`: replays the script
// one action per frame and draws a strip of full-resolution RGB frames (evenly spaced over the
// episode, first and last included) above the 42 x 42 grayscale observation of each, scaled up.
// With --gif every frame is written as FILE_0000.png, FILE_0001.png, ... With a level range in
// --config and no --map or --actions: a contact sheet of --num-envs generated levels.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>

#include "apps/render.h"
#include "batch_envs/action_script.h"
#include "envs/monster_kong/inspect.h"
#include "io/png.h"

namespace shoal::cli {
namespace {

constexpr int kGap = 4, kObsScale = 3;

// A contact sheet of the first --num-envs levels of the config's level range.
void render_level_sheet(const RenderArgs& args) {
  const auto n = static_cast<int32_t>(std::clamp<int64_t>(args.num_envs, 1, 1024));
  int64_t first = 0;
  write_png(args.out, kong_level_sheet(args.config, n, first));
  std::printf("contact sheet of %d levels from id %lld\n", n, static_cast<long long>(first));
}

}  // namespace

void render_monster_kong(const RenderArgs& args) {
  if (args.map.empty() && args.config.is_object() && args.config.contains("levels") &&
      args.actions.empty()) {
    render_level_sheet(args);
    return;
  }
  auto env = make_kong_replay(args.map, args.config, args.seed);
  const auto actions =
      parse_action_script(env->spec(), args.actions.empty() ? "stay" : args.actions);

  // Every frame of the replay, from the reset to the end of the episode or the script.
  std::vector<KongPictures> frames;
  const auto snap = [&] { frames.push_back(kong_pictures(*env, 0)); };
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
  const int32_t w = frames[0].rgb.width, h = frames[0].rgb.height;
  const int32_t n = std::max<int32_t>(1, std::min<int32_t>(args.steps, frames.size()));
  const int32_t obs_h = 42 * kObsScale;
  Image strip(n * w + (n + 1) * kGap, h + obs_h + 3 * kGap, 3, 255);
  for (int32_t k = 0; k < n; ++k) {
    const std::size_t idx = n == 1 ? frames.size() - 1 : k * (frames.size() - 1) / (n - 1);
    const KongPictures& f = frames[idx];
    const int32_t x0 = kGap + k * (w + kGap);
    for (int32_t y = 0; y < h; ++y) std::copy_n(f.rgb.at(0, y), 3 * w, strip.at(x0, kGap + y));
    for (int32_t y = 0; y < obs_h; ++y)
      for (int32_t x = 0; x < 42 * kObsScale; ++x) {
        const uint8_t g = f.gray.pixels[(y / kObsScale) * 42 + x / kObsScale];
        uint8_t* p = strip.at(x0 + x, 2 * kGap + h + y);
        p[0] = p[1] = p[2] = g;
      }
  }
  write_png(args.out, strip);
  std::printf("%zu frames replayed; strip of %d frames\n", frames.size() - 1, n);
}

}  // namespace shoal::cli
