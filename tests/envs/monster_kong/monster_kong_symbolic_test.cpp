// Monster Kong's `symbolic` observation: every byte against values derived here from the env's
// own state columns and from a `grid` env run with the same seed and actions, by hand on a
// kernel body, and its config.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "core/rng.h"
#include "envs/monster_kong/kong_env_util.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

// Random actions biased toward right, jump and up, so that episodes climb, jump and fall.
int32_t exploring_action(int64_t env, int t) {
  CounterRng rng(static_cast<uint64_t>(env), 3, static_cast<uint32_t>(t), RngStream::Policy);
  constexpr int32_t kChoice[10] = {kKongRight, kKongRight, kKongLeft, kKongJump, kKongUp,
                                   kKongUp,    kKongJump,  kKongDown, kKongStay, kKongJump};
  return kChoice[rng.uniform_int(10)];
}

// The symbolic bytes of one env, derived from its state: the centre in half pixels (exact for
// the reference constants, whose positions are multiples of 0.5), clamped into the map.
struct Expected {
  int32_t row, col, x_off, y_off, speed;
};
Expected expected_tail(double x, double y, double speed, int32_t rows, int32_t cols) {
  const double hx = std::clamp(2.0 * x, 0.0, 30.0 * cols - 1.0);
  const double hy = std::clamp(2.0 * y, 0.0, 30.0 * rows - 1.0);
  Expected e;
  e.col = static_cast<int32_t>(std::floor(hx / 30.0));
  e.row = static_cast<int32_t>(std::floor(hy / 30.0));
  e.x_off = static_cast<int32_t>(hx - 30.0 * e.col);
  e.y_off = static_cast<int32_t>(hy - 30.0 * e.row);
  e.speed = static_cast<int32_t>(16.0 * speed) + 128;
  return e;
}

TEST(MonsterKongSymbolic, MatchesTheStateAndTheGridObservation) {
  // Two ladder maps and the target (monsters, fire), random starts and mirrors, one frame per
  // step so that every sub-cell position and speed shows up.
  const nlohmann::json base = {
      {"maps",
       {"monster_kong/target.csv", "monster_kong/ladder_1a.csv", "monster_kong/ladder_3.csv"}},
      {"rpp", true},
      {"fm", true},
      {"action_repeat", 1},
      {"max_episode_steps", 150}};
  nlohmann::json sym_cfg = base, grid_cfg = base;
  sym_cfg["obs"] = "symbolic";
  grid_cfg["obs"] = "grid";
  constexpr int64_t kEnvs = 16;
  auto sym = make_kong(kEnvs, sym_cfg);
  auto grid = make_kong(kEnvs, grid_cfg);
  const int32_t rows = 16, cols = 16, cells = rows * cols;
  ASSERT_EQ(sym->spec().observation.name, "symbolic");
  ASSERT_EQ(sym->spec().observation.shape, std::vector<int64_t>({cells + 7}));
  sym->reset(5);
  grid->reset(5);
  std::vector<int32_t> actions(kEnvs);
  int64_t airborne = 0, rising = 0, on_ladder = 0, off_centre_y = 0, off_centre_x = 0;
  for (int t = 0; t <= 600; ++t) {
    if (t > 0) {
      for (int64_t i = 0; i < kEnvs; ++i) actions[i] = exploring_action(i, t);
      sym->step(actions);
      grid->step(actions);
    }
    const auto* so = reinterpret_cast<const uint8_t*>(sym->observation_bytes().data());
    const auto* go = reinterpret_cast<const uint8_t*>(grid->observation_bytes().data());
    const auto& s = kong_state(*sym);
    for (int64_t i = 0; i < kEnvs; ++i) {
      const uint8_t* srow = so + i * (cells + 7);
      const uint8_t* grow = go + i * (cells + 2);
      // The codes and the player's cell are the grid observation's.
      for (int32_t c = 0; c < cells + 2; ++c)
        ASSERT_EQ(srow[c], grow[c]) << "step " << t << " env " << i << " byte " << c;
      ASSERT_EQ(2.0 * s.x[i], std::floor(2.0 * s.x[i])) << "x not a multiple of 0.5";
      ASSERT_EQ(2.0 * s.y[i], std::floor(2.0 * s.y[i])) << "y not a multiple of 0.5";
      ASSERT_EQ(s.speed[i], std::floor(s.speed[i])) << "speed not whole";
      const Expected e = expected_tail(s.x[i], s.y[i], s.speed[i], rows, cols);
      const uint8_t* tail = srow + cells;
      ASSERT_EQ(tail[0], e.row) << "step " << t << " env " << i;
      ASSERT_EQ(tail[1], e.col) << "step " << t << " env " << i;
      ASSERT_EQ(tail[2], e.x_off) << "step " << t << " env " << i << " x " << s.x[i];
      ASSERT_EQ(tail[3], e.y_off) << "step " << t << " env " << i << " y " << s.y[i];
      ASSERT_EQ(tail[4], e.speed) << "step " << t << " env " << i << " speed " << s.speed[i];
      ASSERT_EQ(tail[5], s.jumping[i] ? 1 : 0);
      ASSERT_EQ(tail[6], s.on_ladder[i] ? 1 : 0);
      airborne += s.jumping[i];
      rising += s.speed[i] > 0;
      on_ladder += s.on_ladder[i];
      off_centre_y += e.y_off != 15;
      off_centre_x += e.x_off != 15;
    }
  }
  // The run covered what the grid observation cannot tell apart.
  EXPECT_GT(airborne, 100);
  EXPECT_GT(rising, 100);
  EXPECT_GT(on_ladder, 20);
  EXPECT_GT(off_centre_y, 100);
  EXPECT_GT(off_centre_x, 100);
}

TEST(MonsterKongSymbolic, StandingAndMidJumpInOneCellDiffer) {
  // By hand: 3 x 4 map, player at row 1 column 1 (centre 22.5, 22.5).
  const KongLayout l = kong_layout("9,9,9,9\n9,21,20,9\n9,1,1,9\n");
  MonsterKongModel m;
  m.rows = l.rows;
  m.cols = l.cols;
  m.layouts = {l};
  KongBody b = kong_spawn(l, m.params);
  std::vector<uint8_t> grid(14), standing(19), jumping(19);
  m.obs = KongObs::Grid;
  kong_write_full_obs(m, l, 0, b, grid.data());
  m.obs = KongObs::Symbolic;
  ASSERT_EQ(m.obs_row_bytes(), 19u);
  kong_write_full_obs(m, l, 0, b, standing.data());
  // The same cell 4.5 px higher and 1 px right, rising at 3 px per frame.
  b.y -= 4.5f;
  b.x += 1.0f;
  b.speed = 3.0f;
  b.jumping = 1;
  kong_write_full_obs(m, l, 0, b, jumping.data());
  const std::vector<uint8_t> codes = {9, 9, 9, 9, 9, 0, 20, 9, 9, 1, 1, 9};
  for (int c = 0; c < 12; ++c) {
    EXPECT_EQ(standing[c], codes[c]) << c;
    EXPECT_EQ(jumping[c], codes[c]) << c;
  }
  EXPECT_EQ(grid[12], 1);
  EXPECT_EQ(grid[13], 1);
  // Standing: cell (1, 1), offsets 7.5 px = 15 half pixels, speed 0 -> 128, no flags.
  EXPECT_EQ(std::vector<uint8_t>(standing.begin() + 12, standing.end()),
            std::vector<uint8_t>({1, 1, 15, 15, 128, 0, 0}));
  // Mid-jump: x 23.5 -> offset 8.5 px = 17; y 18 -> offset 3 px = 6; speed 3 -> 176; jumping.
  EXPECT_EQ(std::vector<uint8_t>(jumping.begin() + 12, jumping.end()),
            std::vector<uint8_t>({1, 1, 17, 6, 176, 1, 0}));
}

TEST(MonsterKongSymbolic, ClampsAPlayerBelowTheMap) {
  const KongLayout l = kong_layout("9,9,9\n9,21,9\n9,20,9\n");
  KongBody b = kong_spawn(l);
  b.y = 60.0f;       // 15 px below the last row
  b.speed = -20.0f;  // beyond the byte's range
  uint8_t tail[kKongSymbolicTail];
  kong_write_symbolic_tail(l, b, tail);
  EXPECT_EQ(tail[0], 2);   // last row
  EXPECT_EQ(tail[3], 29);  // last half pixel of it
  EXPECT_EQ(tail[4], 0);   // speed clamped at the byte's floor
}

TEST(MonsterKongSymbolic, UnknownObsNamesTheChoices) {
  const auto msg = error_message<ConfigError>([] { make_kong(1, {{"obs", "state"}}); });
  EXPECT_NE(msg.find("\"state\""), std::string::npos) << msg;
  EXPECT_NE(msg.find("\"symbolic\""), std::string::npos) << msg;
}

}  // namespace
}  // namespace shoal
