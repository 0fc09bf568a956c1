// Monster Kong's player camera (envs/monster_kong/camera.h): frames against a per-pixel
// reference, hand-checked pixels, the stack over steps and resets, threads, config errors.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <vector>

#include "core/error.h"
#include "core/rng.h"
#include "envs/monster_kong/batch.h"
#include "envs/monster_kong/kong_env_util.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;
using ::testing::AllOf;
using ::testing::HasSubstr;

bool in_box(int32_t x, int32_t y, int32_t left, int32_t top, int32_t w, int32_t h) {
  return x >= left && x < left + w && y >= top && y < top + h;
}

// The camera frame by its definition, one output pixel at a time: the screen point under the
// pixel's sample (the window is 2W x 2H, centred on the player box's centre), then the topmost
// thing there (player, princess, a live monster, the tile; wall off the screen).
std::vector<uint8_t> reference_camera(const KongLayout& l, const KongParams& p, int32_t size,
                                      const KongBody& b, uint32_t alive, int32_t player_left,
                                      int32_t player_top) {
  const int32_t sw = l.cols * kKongCell - 10, sh = l.rows * kKongCell - 10;
  const int32_t ox = player_left + p.player_w / 2 - sw, oy = player_top + p.player_h / 2 - sh;
  std::vector<uint8_t> f(static_cast<std::size_t>(size) * size);
  for (int32_t v = 0; v < size; ++v)
    for (int32_t u = 0; u < size; ++u) {
      const int32_t x = ox + ((2 * u + 1) * 2 * sw) / (2 * size);
      const int32_t y = oy + ((2 * v + 1) * 2 * sh) / (2 * size);
      uint8_t g = kKongGrayWall;
      if (x >= 0 && y >= 0 && x < sw && y < sh) {
        const uint8_t code = l.codes[(y / kKongCell) * l.cols + x / kKongCell];
        g = code == kKongLadder       ? kKongGrayLadder
            : code == kKongFire       ? kKongGrayFire
            : kong_is_wall_code(code) ? kKongGrayWall
                                      : kKongGrayEmpty;
      }
      for (std::size_t k = 0; k < l.monster_cells.size(); ++k)
        if (((alive >> k) & 1u) &&
            in_box(x, y, (l.monster_cells[k] % l.cols) * kKongCell,
                   (l.monster_cells[k] / l.cols) * kKongCell, kKongCell, kKongCell))
          g = kKongGrayMonster;
      if (in_box(x, y, b.princess_left, b.princess_top, p.princess_w, p.princess_h))
        g = kKongGrayPrincess;
      if (in_box(x, y, player_left, player_top, p.player_w, p.player_h)) g = kKongGrayPlayer;
      f[static_cast<std::size_t>(v) * size + u] = g;
    }
  return f;
}

nlohmann::json camera_config(int32_t size) {
  return {{"obs", "pixels"}, {"camera", "player"}, {"obs_size", size}};
}

TEST(MonsterKongCamera, FramesMatchThePerPixelReference) {
  // Every shipped map, mirrored or not, player boxes anywhere on and around the screen (the
  // window then hangs far over the edges), random monsters alive, odd and even sizes.
  int64_t checked = 0;
  for (const auto& name : shipped_kong_maps()) {
    nlohmann::json config = camera_config(42);
    config["maps"] = {name};
    config["fm"] = true;
    const MonsterKongModel m0 = build_monster_kong_model(monster_kong_spec(config));
    for (int32_t size : {31, 42, 56, 64}) {
      const KongSampler s = kong_camera_sampler(size, m0.rows, m0.cols);
      std::vector<uint8_t> got(static_cast<std::size_t>(size) * size);
      for (int32_t layout = 0; layout < 2; ++layout) {
        const KongLayout& l = m0.layouts[layout];
        for (uint32_t t = 0; t < 20; ++t) {
          CounterRng r(11, static_cast<uint32_t>(size), t, RngStream::Policy);
          KongBody b = kong_spawn(l, m0.params);
          const int32_t left = static_cast<int32_t>(r.uniform_int(l.cols * kKongCell + 40)) - 20;
          const int32_t top = static_cast<int32_t>(r.uniform_int(l.rows * kKongCell + 40)) - 20;
          const auto alive = static_cast<uint32_t>(r.uniform_int(1u << 16));
          kong_render_camera(l, m0.params, s, b, alive, left, top, got.data());
          ASSERT_EQ(got, reference_camera(l, m0.params, size, b, alive, left, top))
              << name << " layout " << layout << " size " << size << " try " << t;
          ++checked;
        }
      }
    }
  }
  EXPECT_GT(checked, 800);
}

TEST(MonsterKongCamera, HandCheckedPixelsOfTheSpawnFrame) {
  // Size 46 over the 460-px window samples x = origin + 10 u + 5. The target map's player
  // spawns with its box at x 15..29, y 210..224 (centre 22, 217), so the window's origin is
  // (22 - 230, 217 - 230) = (-208, -13): screen x = 10 u - 203, y = 10 v - 8.
  nlohmann::json config = camera_config(46);
  config["maps"] = {"monster_kong/target.csv"};
  auto env = make_kong(1, config);
  env->reset(uint64_t{0});
  const auto obs = env->observation<uint8_t>();
  ASSERT_EQ(obs.size(), 4u * 46 * 46);
  const auto px = [&](int u, int v) { return obs[3 * 46 * 46 + v * 46 + u]; };
  // The player: x 15..29 -> u 22-23; y 210..224 -> v 22-23 (the middle of the frame).
  for (int u : {22, 23})
    for (int v : {22, 23}) EXPECT_EQ(px(u, v), kKongGrayPlayer) << u << "," << v;
  EXPECT_EQ(px(24, 22), kKongGrayEmpty);  // x 37: right of the player
  EXPECT_EQ(px(21, 22), kKongGrayWall);   // x 7: the left boundary column
  EXPECT_EQ(px(5, 22), kKongGrayWall);    // x -153: off the map
  EXPECT_EQ(px(22, 24), kKongGrayWall);   // y 232: below the screen's last row (229)
  // The princess (row 6, column 11: box x 163..180, y 86..108) -> u 37-38, v 10-11.
  for (int u : {37, 38})
    for (int v : {10, 11}) EXPECT_EQ(px(u, v), kKongGrayPrincess) << u << "," << v;
  EXPECT_EQ(px(39, 10), kKongGrayEmpty);  // x 187
  // The stack starts as four copies of the first frame.
  for (int k = 0; k < 3; ++k)
    EXPECT_TRUE(std::equal(obs.begin() + k * 46 * 46, obs.begin() + (k + 1) * 46 * 46,
                           obs.begin() + 3 * 46 * 46));
}

TEST(MonsterKongCamera, StackIsTheLastFourCameraRendersOfTheState) {
  // Random actions on an unlimited level range (each reset draws a new level into the env's
  // layout) and on every shipped map with all randomizations, 150 envs on 2 threads: each
  // step's stack is the previous one shifted by a frame and a camera render of the new state
  // (after an autoreset, four renders of the new state), and the player stays in the middle.
  const nlohmann::json levels = {{"levels", {{"family", "target"}, {"start", 1000}, {"count", 0}}}};
  const nlohmann::json maps = {
      {"maps", shipped_kong_maps()}, {"rpp", true}, {"spr", true}, {"fm", true}};
  for (const auto& base : {levels, maps}) {
    nlohmann::json config = camera_config(56);
    config.merge_patch(base);
    config["max_episode_steps"] = 40;
    const int64_t n = 150;
    constexpr int32_t kS = 56;
    auto env = make_kong(n, config, {2, 0});
    const auto& m = dynamic_cast<const VectorEnv<MonsterKongEnv>&>(*env).model();
    ASSERT_TRUE(m.backgrounds.empty());
    const std::size_t frame = kS * kS, row = 4 * frame;
    env->reset(uint64_t{17});
    std::vector<uint8_t> prev(env->observation<uint8_t>().begin(),
                              env->observation<uint8_t>().end());
    std::vector<uint8_t> ended(n, 0);
    std::vector<int32_t> actions(n);
    int64_t resets = 0;
    for (int t = 1; t <= 100; ++t) {
      random_kong_actions(actions, 2, t);
      env->step(actions);
      const auto obs = env->observation<uint8_t>();
      const auto& s = kong_state(*env);
      for (int64_t i = 0; i < n; ++i) {
        const KongBody b = s.body(i);
        const auto want = reference_camera(m.layouts[s.layout[i]], m.params, kS, b, b.alive,
                                           kong_box_origin(b.x, m.params.player_w),
                                           kong_box_origin(b.y, m.params.player_h));
        const uint8_t* got = obs.data() + i * row;
        const uint8_t* old = prev.data() + i * row;
        for (int k = 0; k < 3; ++k)
          ASSERT_TRUE(std::equal(got + k * frame, got + (k + 1) * frame,
                                 ended[i] ? want.data() : old + (k + 1) * frame))
              << "step " << t << " env " << i << " frame " << k;
        ASSERT_TRUE(std::equal(got + 3 * frame, got + row, want.data()))
            << "step " << t << " env " << i;
        ASSERT_EQ(got[3 * frame + (kS / 2) * kS + kS / 2], kKongGrayPlayer);
        resets += ended[i];
        ended[i] = env->terminated()[i] || env->truncated()[i];
      }
      prev.assign(obs.begin(), obs.end());
    }
    EXPECT_GT(resets, n);  // the 40-step limit alone resets every env twice
  }
}

TEST(MonsterKongCamera, OneAndTwoThreadsGiveTheSameBits) {
  nlohmann::json config = camera_config(56);
  config["levels"] = {{"family", "target"}, {"start", 1000}, {"count", 0}};
  config["max_episode_steps"] = 30;
  auto one = make_kong(100, config, {1, 0});
  auto two = make_kong(100, config, {2, 0});
  one->reset(uint64_t{5});
  two->reset(uint64_t{5});
  std::vector<int32_t> actions(100);
  for (int t = 0; t < 60; ++t) {
    for (int64_t i = 0; i < 100; ++i) actions[i] = static_cast<int32_t>((i * 7 + t * 3) % 6);
    one->step(actions);
    two->step(actions);
    const auto a = one->observation<uint8_t>(), b = two->observation<uint8_t>();
    ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << "step " << t;
  }
}

TEST(MonsterKongCamera, BadCameraNamesTheChoicesAndTheObservation) {
  const auto error = [](const nlohmann::json& config) {
    return error_message<ConfigError>([&] { make_kong(2, config); });
  };
  EXPECT_THAT(error({{"camera", "chase"}}),
              AllOf(HasSubstr("MonsterKong-v0"), HasSubstr("'camera'"), HasSubstr("\"chase\""),
                    HasSubstr("\"map\""), HasSubstr("\"player\"")));
  EXPECT_THAT(error({{"camera", "player"}, {"obs", "symbolic"}}),
              AllOf(HasSubstr("'camera' = \"player\""), HasSubstr("\"obs\": \"pixels\""),
                    HasSubstr("\"symbolic\"")));
  EXPECT_THAT(error({{"camera", 1}}), HasSubstr("'camera'"));
}

}  // namespace
}  // namespace shoal
