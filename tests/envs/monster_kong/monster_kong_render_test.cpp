// Monster Kong pixel observations: a golden 42 x 42 frame, hand-checked pixels, the stack.
#include <gtest/gtest.h>

#include <cstdlib>
#include <cstring>

#include "core/rng.h"
#include "envs/monster_kong/batch.h"
#include "envs/monster_kong/kong_env_util.h"
#include "io/png.h"

namespace shoal {
namespace {

using namespace shoal::testing;

constexpr int kS = 42;

// Frames of the target map: after reset, then after right, jump, right (action repeat 4).
std::vector<std::vector<uint8_t>> target_frames() {
  auto env = make_kong(1, {{"maps", {"monster_kong/target.csv"}}, {"obs", "pixels"}});
  env->reset(uint64_t{0});
  std::vector<std::vector<uint8_t>> frames;
  const auto last = [&] {
    const auto obs = env->observation<uint8_t>();
    return std::vector<uint8_t>(obs.end() - kS * kS, obs.end());
  };
  frames.push_back(last());
  for (int32_t a : {kKongRight, kKongJump, kKongRight}) {
    env->step(std::vector<int32_t>{a});
    frames.push_back(last());
  }
  return frames;
}

TEST(MonsterKongRender, TargetFramesMatchTheGoldenImage) {
  const auto frames = target_frames();
  Image got(kS * static_cast<int32_t>(frames.size()), kS, 1);
  for (std::size_t k = 0; k < frames.size(); ++k)
    for (int v = 0; v < kS; ++v)
      std::memcpy(got.at(static_cast<int32_t>(k) * kS, v), frames[k].data() + v * kS, kS);
  const std::string path = std::string(SHOAL_TEST_DATA_DIR) + "/monster_kong_target_42.png";
  if (std::getenv("SHOAL_UPDATE_GOLDEN") != nullptr) write_png(path, got);
  const Image golden = read_png(path);
  ASSERT_EQ(golden.width, got.width);
  ASSERT_EQ(golden.height, got.height);
  ASSERT_EQ(golden.channels, 1);
  EXPECT_TRUE(golden.pixels == got.pixels);
}

TEST(MonsterKongRender, HandCheckedPixelsOfTheSpawnFrame) {
  // The 230-px screen is sampled at ((2u + 1) * 230) / 84. The player spawns at row 14, column
  // 1: box x 15..29, y 210..224 -> columns u 3-4, rows v 38-40. The boundary wall covers
  // x 0..14 -> u 0-2. The princess (row 6, column 11, box x 163..180, y 86..108) covers u 30-32
  // and v 16-19; the monster (row 6, column 9, x 135..149, y 90..104) covers u 25-26, v 16-18.
  const auto f = target_frames()[0];
  const auto px = [&](int u, int v) { return f[v * kS + u]; };
  for (int u : {3, 4})
    for (int v : {38, 39, 40}) EXPECT_EQ(px(u, v), kKongGrayPlayer) << u << "," << v;
  EXPECT_EQ(px(5, 39), kKongGrayEmpty);
  EXPECT_EQ(px(3, 41), kKongGrayWall);  // y 227: the bottom boundary
  for (int u : {0, 1, 2}) EXPECT_EQ(px(u, 20), kKongGrayWall);
  for (int u : {30, 31, 32})
    for (int v : {16, 17, 18, 19}) EXPECT_EQ(px(u, v), kKongGrayPrincess) << u << "," << v;
  EXPECT_EQ(px(33, 17), kKongGrayEmpty);  // x 183: right of the princess
  for (int u : {25, 26})
    for (int v : {16, 17, 18}) EXPECT_EQ(px(u, v), kKongGrayMonster) << u << "," << v;
  EXPECT_EQ(px(25, 19), kKongGrayWall);  // y 106: the floor (row 7) under the monster
}

TEST(MonsterKongRender, FrameStackShiftsOldestFirst) {
  auto env = make_kong(2, {{"maps", {"monster_kong/target.csv"}}, {"obs", "pixels"}});
  env->reset(uint64_t{0});
  const auto copy = [&] {
    const auto o = env->observation<uint8_t>();
    return std::vector<uint8_t>(o.begin(), o.end());
  };
  const auto before = copy();
  ASSERT_EQ(before.size(), 2u * 4 * kS * kS);
  for (int k = 1; k < 4; ++k)  // reset fills the stack with the first frame
    EXPECT_TRUE(std::equal(before.begin(), before.begin() + kS * kS, before.begin() + k * kS * kS));
  env->step(std::vector<int32_t>{kKongRight, kKongStay});
  const auto after = copy();
  const std::size_t frame = kS * kS, row = 4 * frame;
  EXPECT_TRUE(std::equal(after.begin(), after.begin() + 3 * frame, before.begin() + frame));
  EXPECT_FALSE(std::equal(after.begin() + 3 * frame, after.begin() + row, before.begin()));
  // Env 1 stood still: its newest frame equals the old one.
  EXPECT_TRUE(
      std::equal(after.begin() + row + 3 * frame, after.begin() + 2 * row, before.begin() + row));
}

TEST(MonsterKongRender, StackIsTheLastFourRendersOfTheState) {
  // The step composes the whole stack from a history of older states; check it against the
  // plain definition on every step: the previous stack shifted by one frame, then a render of
  // the new state (after an autoreset: four renders of the new state). Random actions over
  // every shipped map with all randomizations, so stomps, deaths, wins and resets occur. 150
  // envs on 2 threads: each chunk spans more than one of the runner's 64-env blocks.
  const int64_t n = 150;
  auto env = make_kong(n,
                       {{"maps", shipped_kong_maps()},
                        {"obs", "pixels"},
                        {"rpp", true},
                        {"spr", true},
                        {"fm", true},
                        {"max_episode_steps", 40}},
                       {2, 0});
  const auto& venv = dynamic_cast<const VectorEnv<MonsterKongEnv>&>(*env);
  const MonsterKongModel& m = venv.model();
  const std::size_t frame = kS * kS, row = 4 * frame;
  env->reset(uint64_t{17});
  std::vector<uint8_t> prev(env->observation<uint8_t>().begin(), env->observation<uint8_t>().end());
  std::vector<uint8_t> ended(n, 0), want(frame);
  std::vector<int32_t> actions(n);
  int64_t stomps = 0;
  for (int t = 1; t <= 120; ++t) {
    random_kong_actions(actions, 2, t);
    env->step(actions);
    const auto obs = env->observation<uint8_t>();
    const auto& s = kong_state(*env);
    for (int64_t i = 0; i < n; ++i) {
      const int32_t layout = s.layout[i];
      kong_render_gray(m.layouts[layout], m.params, m.sampler, m.backgrounds[layout].data(),
                       s.body(i), want.data());
      const uint8_t* got = obs.data() + i * row;
      const uint8_t* old = prev.data() + i * row;
      for (int k = 0; k < 3; ++k)
        ASSERT_TRUE(std::equal(got + k * frame, got + (k + 1) * frame,
                               ended[i] ? want.data() : old + (k + 1) * frame))
            << "step " << t << " env " << i << " frame " << k;
      ASSERT_TRUE(std::equal(got + 3 * frame, got + row, want.data()))
          << "step " << t << " env " << i;
      stomps += s.alive[i] != (1u << m.layouts[layout].monster_cells.size()) - 1u;
      ended[i] = env->terminated()[i] || env->truncated()[i];
    }
    prev.assign(obs.begin(), obs.end());
  }
  EXPECT_GT(stomps, 0);  // some frames show a stomped monster
}

TEST(MonsterKongRender, StackMatchesRendersOfArbitraryHistories) {
  // The step keeps each scratch frame's static picture from one env to the next and only undoes
  // and redraws the player box. Histories that make that go wrong if any key is missed: envs in a
  // row on one map whose older frames and current state alternate between two sets of monsters
  // alive, with the princess in either place and the player's boxes often over the monster that
  // differs. Every frame is checked against a whole render.
  const nlohmann::json config = {
      {"maps", {"monster_kong/target.csv"}}, {"obs", "pixels"}, {"spr", true}};
  const MonsterKongModel m = build_monster_kong_model(monster_kong_spec(config));
  const KongLayout& l = m.layouts[0];
  ASSERT_FALSE(l.monster_cells.empty());
  const int64_t n = 600;
  MonsterKongState s(n, m);
  const int32_t h = s.history;
  ASSERT_EQ(h, 3);
  const uint32_t all = (1u << l.monster_cells.size()) - 1u;
  const int32_t cell = l.monster_cells[0];
  const int32_t monster_left = (cell % l.cols) * kKongCell,
                monster_top = (cell / l.cols) * kKongCell;
  std::vector<int32_t> actions(n, kKongStay), steps_before(n, 0);
  std::vector<int32_t> left(n * h), top(n * h);
  std::vector<uint32_t> alive(n * h);
  for (int64_t i = 0; i < n; ++i) {
    CounterRng rng(3, static_cast<uint32_t>(i), 0);
    monster_kong_reset(m, s, i, rng);
    CounterRng r(5, static_cast<uint32_t>(i), 0, RngStream::Policy);
    s.alive[i] = r.uniform_int(2) ? all : all & ~1u;
    for (int32_t k = 0; k < h; ++k) {
      const bool over = r.uniform_int(2) == 0;
      s.hist_left[i * h + k] = over ? monster_left - 3 + static_cast<int32_t>(r.uniform_int(7))
                                    : static_cast<int32_t>(r.uniform_int(l.cols * kKongCell));
      s.hist_top[i * h + k] = over ? monster_top - 3 + static_cast<int32_t>(r.uniform_int(7))
                                   : static_cast<int32_t>(r.uniform_int(l.rows * kKongCell));
      s.hist_alive[i * h + k] = r.uniform_int(2) ? all : all & ~1u;
    }
  }
  std::copy(s.hist_left.data(), s.hist_left.data() + n * h, left.begin());
  std::copy(s.hist_top.data(), s.hist_top.data() + n * h, top.begin());
  std::copy(s.hist_alive.data(), s.hist_alive.data() + n * h, alive.begin());
  std::vector<StepResult> out(n);
  {
    const MonsterKongStepper st(m, s);
    st.step_block(0, n, actions.data(), steps_before.data(), out.data());
  }
  const std::size_t frame = kS * kS;
  std::vector<uint8_t> want(frame);
  int64_t differs = 0;
  for (int64_t i = 0; i < n; ++i) {
    const uint8_t* got = s.obs.data() + i * s.row_bytes;
    const KongBody b = s.body(i);
    for (int32_t k = 0; k < h; ++k) {
      KongBody old = b;
      old.alive = alive[i * h + k];
      differs += old.alive != b.alive;
      kong_render_gray_at(l, m.params, m.sampler, m.backgrounds[0].data(), old, left[i * h + k],
                          top[i * h + k], want.data());
      ASSERT_TRUE(std::equal(want.begin(), want.end(), got + k * frame))
          << "env " << i << " frame " << k;
    }
    kong_render_gray(l, m.params, m.sampler, m.backgrounds[0].data(), b, want.data());
    ASSERT_TRUE(std::equal(want.begin(), want.end(), got + h * frame)) << "env " << i;
  }
  EXPECT_GT(differs, n / 2);  // many older frames show other monsters than the newest
}

}  // namespace
}  // namespace shoal
