// The 16-lane Monster Kong frame (envs/monster_kong/lanes.h) against the scalar step: its
// arithmetic pieces, and whole block steps from arbitrary states, bit for bit.
#include <gtest/gtest.h>

#include <cstring>
#include <string>
#include <vector>

#include "core/rng.h"
#include "envs/monster_kong/batch.h"
#include "envs/monster_kong/env.h"
#include "envs/monster_kong/kong_env_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

TEST(MonsterKongLanes, DivisionByFifteenIsExactOverItsRange) {
  for (int32_t n = 0; n <= kKongDiv15Max; ++n) ASSERT_EQ(kong_div15(n), n / 15) << n;
  // The largest map's clamped pixel plus one cell stays inside that range.
  EXPECT_LE(256 * kKongCell, kKongDiv15Max);
}

TEST(MonsterKongLanes, SpanTableHoldsTheUnionOfEveryBoxsCells) {
  const EnvSpec spec = monster_kong_spec({{"maps", shipped_kong_maps()}});
  const MonsterKongModel m = build_monster_kong_model(spec);
  ASSERT_FALSE(m.span.empty());
  for (int32_t k = 0; k < static_cast<int32_t>(m.layouts.size()); ++k) {
    const KongLayout& l = m.layouts[k];
    // Boxes of 15 x 15 and smaller, everywhere on the map and into the padding beyond it.
    for (int32_t size : {15, 8, 1})
      for (int32_t top = -25; top <= l.rows * kKongCell + 10; ++top)
        for (int32_t left = -25; left <= l.cols * kKongCell + 10; ++left) {
          const KongSpan s = kong_span(l, left, top, size, size);
          ASSERT_EQ(m.span.at(m.span.layout_base(k), s), kong_span_flags<false>(l, s))
              << "layout " << k << " box " << size << " at " << left << ", " << top;
        }
  }
}

// n envs of `config` in arbitrary states: a reset, then the player anywhere on the map (and a
// little outside it) on the half-pixel grid, any speed, flags and monsters alive.
struct KongBatch {
  MonsterKongModel model;
  MonsterKongState state;
  KongBatch(const nlohmann::json& config, int64_t n)
      : model(build_monster_kong_model(monster_kong_spec(config))), state(n, model) {
    for (int64_t i = 0; i < n; ++i) {
      CounterRng rng(7, static_cast<uint32_t>(i), 0);
      monster_kong_reset(model, state, i, rng);
      CounterRng r(11, static_cast<uint32_t>(i), 1, RngStream::Policy);
      const int32_t w = model.cols * kKongCell, h = model.rows * kKongCell;
      state.x[i] = 0.5f * static_cast<float>(static_cast<int32_t>(r.uniform_int(2 * w + 60)) - 30);
      state.y[i] = 0.5f * static_cast<float>(static_cast<int32_t>(r.uniform_int(2 * h + 60)) - 30);
      state.speed[i] = 0.5f * static_cast<float>(static_cast<int32_t>(r.uniform_int(33)) - 16);
      state.jumping[i] = static_cast<uint8_t>(r.uniform_int(2));
      state.on_ladder[i] = static_cast<uint8_t>(r.uniform_int(2));
      state.alive[i] &= r.next4()[0];
    }
  }
};

// Steps copies of one batch env by env (step) and by blocks (step_block) for several steps with
// the same actions, and compares every column, observation byte and result.
// Steps before are drawn up to max_steps_before, a quarter of them within 3 of it (where the
// frame limit falls).
void expect_blocks_match_steps(const nlohmann::json& config, int64_t n, int steps,
                               int32_t max_steps_before) {
  SCOPED_TRACE(config.dump());
  KongBatch one(config, n), block(config, n);
  std::vector<int32_t> actions(n), steps_before(n);
  std::vector<StepResult> out(n);
  for (int t = 0; t < steps; ++t) {
    for (int64_t i = 0; i < n; ++i) {
      CounterRng r(13, static_cast<uint32_t>(i), static_cast<uint32_t>(t), RngStream::Policy);
      actions[i] = static_cast<int32_t>(r.uniform_int(kKongNumActions));
      const bool near_limit = r.uniform_int(4) == 0;
      steps_before[i] = near_limit ? max_steps_before - static_cast<int32_t>(r.uniform_int(4))
                                   : static_cast<int32_t>(r.uniform_int(max_steps_before + 1));
    }
    {
      const MonsterKongStepper st(one.model, one.state);
      for (int64_t i = 0; i < n; ++i) out[i] = st.step(i, actions[i], steps_before[i] + 1);
    }
    std::vector<StepResult> got(n);
    {
      const MonsterKongStepper st(block.model, block.state);
      EXPECT_EQ(st.uses_lanes(), kKongHasLanes);
      // Blocks of the runner's size and ragged ones, so that partial lane groups are stepped.
      for (int64_t b = 0; b < n;) {
        const int64_t e = std::min(n, b + (b % 3 == 0 ? 64 : 23));
        st.step_block(b, e, actions.data(), steps_before.data(), got.data() + b);
        b = e;
      }
    }
    for (int64_t i = 0; i < n; ++i) {
      const std::string where = "step " + std::to_string(t) + " env " + std::to_string(i);
      ASSERT_EQ(got[i].reward, out[i].reward) << where;
      ASSERT_EQ(got[i].terminated, out[i].terminated) << where;
      ASSERT_EQ(got[i].truncated, out[i].truncated) << where;
      ASSERT_EQ(block.state.x[i], one.state.x[i]) << where;
      ASSERT_EQ(block.state.y[i], one.state.y[i]) << where;
      ASSERT_EQ(block.state.speed[i], one.state.speed[i]) << where;
      ASSERT_EQ(block.state.jumping[i], one.state.jumping[i]) << where;
      ASSERT_EQ(block.state.on_ladder[i], one.state.on_ladder[i]) << where;
      ASSERT_EQ(block.state.alive[i], one.state.alive[i]) << where;
      ASSERT_EQ(block.state.cause[i], one.state.cause[i]) << where;
    }
    ASSERT_EQ(std::memcmp(block.state.obs.data(), one.state.obs.data(), block.state.obs.size()), 0)
        << "observations after step " << t;
  }
}

TEST(MonsterKongLanes, BlocksMatchTheScalarStepFromArbitraryStates) {
  // Every shipped map with randomisation, repeat 1 and 4; the frame limit falls inside steps.
  const auto maps = nlohmann::json(shipped_kong_maps());
  for (int repeat : {1, 4})
    expect_blocks_match_steps({{"maps", maps},
                               {"rpp", true},
                               {"spr", true},
                               {"fm", true},
                               {"obs", "symbolic"},
                               {"action_repeat", repeat}},
                              1000, 12, 2001 / repeat + 1);
  // The other observations and the PLE constants.
  const nlohmann::json target = {"monster_kong/target.csv"};
  expect_blocks_match_steps(
      {{"maps", target}, {"obs", "grid"}, {"max_episode_frames", 40}, {"action_repeat", 3}}, 200,
      10, 14);
  expect_blocks_match_steps({{"maps", target}, {"obs", "pixels"}}, 100, 5, 500);
  // Rows that start and end anywhere in a cache line (9 x 9 x 3 = 243 bytes), and rows of 64.
  expect_blocks_match_steps(
      {{"maps", target}, {"obs", "pixels"}, {"obs_size", 9}, {"frame_stack", 3}}, 100, 5, 500);
  expect_blocks_match_steps(
      {{"maps", target}, {"obs", "pixels"}, {"obs_size", 8}, {"frame_stack", 1}}, 100, 5, 500);
  expect_blocks_match_steps(
      {{"preset", "ple"}, {"maps", {"monster_kong/ladder_2a.csv"}}, {"obs", "grid"}}, 200, 10, 10);
}

TEST(MonsterKongLanes, LargeBoxesStepEnvByEnv) {
  // A box wider than a cell may span three columns, which the table does not hold.
  KongBatch b({{"maps", {"monster_kong/target.csv"}}}, 8);
  EXPECT_EQ(MonsterKongStepper(b.model, b.state).uses_lanes(), kKongHasLanes);
  b.model.params.player_w = 20;
  EXPECT_FALSE(MonsterKongStepper(b.model, b.state).uses_lanes());
}

}  // namespace
}  // namespace shoal
