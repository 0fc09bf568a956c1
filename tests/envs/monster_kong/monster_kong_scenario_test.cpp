// Scripted Monster Kong scenes, checked frame by frame against positions derived by hand from
// the reference frame semantics (docs/monster_kong.md). Frame k in the comments is the k-th key
// press.
// Unit facts used throughout: tiles are centred at cell * 15 + 7.5; a 15 x 15 box starts at
// trunc(centre) - 7; a player standing after a landing has y = floor centre - 16; a jump
// starts at speed 7 and loses 1 per frame down to -8. A fall starts in the frame that finds
// nothing 2 px below the box, and that frame already runs the airborne update (y -= 0, speed
// becomes -1), so the player is 1 px lower one frame later, then 2, 3, ... px per frame.
#include <gtest/gtest.h>

#include <algorithm>

#include "envs/monster_kong/kong_env_util.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

// Row strings of 16 codes; B boundary, # wall, H ladder, F fire, M monster, P princess, S start.
std::string kong_text(const std::vector<std::string>& rows) {
  std::string out;
  for (const auto& r : rows) {
    for (std::size_t c = 0; c < r.size(); ++c) {
      const char ch = r[c];
      const int code = ch == 'B'   ? 9
                       : ch == '#' ? 1
                       : ch == 'H' ? 2
                       : ch == 'F' ? 12
                       : ch == 'M' ? 11
                       : ch == 'P' ? 20
                       : ch == 'S' ? 21
                                   : 0;
      out += std::string(c ? "," : "") + std::to_string(code);
    }
    out += "\n";
  }
  return out;
}

struct Expect {
  int32_t action;
  float x, y;
  int jumping;  // -1: not checked
  int32_t cause;
};

// Runs the frames and checks each one; returns the body after the last.
KongBody play(const KongLayout& l, const std::vector<Expect>& frames, KongBody b) {
  const KongParams p;
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto& e = frames[k];
    const int32_t cause = kong_frame(l, p, b, e.action);
    SCOPED_TRACE("frame " + std::to_string(k + 1));
    EXPECT_EQ(b.x, e.x);
    EXPECT_EQ(b.y, e.y);
    if (e.jumping >= 0) {
      EXPECT_EQ(b.jumping, e.jumping);
    }
    EXPECT_EQ(cause, e.cause);
    if (cause != kKongRunning) break;
  }
  return b;
}

const std::vector<std::string> kFirePit = {"BBBBBBBBBBBBBBBB", "B..............B",
                                           "B..............B", "BS..F.........PB",
                                           "BBBBBBBBBBBBBBBB"};

TEST(MonsterKongScenario, WalkIntoFireAndDie) {
  // Start x 22.5 (box 15..29); fire box 60..74. Five presses of right: box 50..64 touches it.
  const auto l = kong_layout(kong_text(kFirePit));
  const int32_t R = kKongRight;
  play(l,
       {{R, 29.5f, 52.5f, 0, 0},
        {R, 36.5f, 52.5f, 0, 0},
        {R, 43.5f, 52.5f, 0, 0},
        {R, 50.5f, 52.5f, 0, 0},
        {R, 57.5f, 52.5f, 0, kKongBurnt}},
       kong_spawn(l));
}

TEST(MonsterKongScenario, JumpOverASingleFirePitAndSurvive) {
  // Three steps right (x 43.5), jump (y 52.5 - 7), then right every frame while the speed runs
  // 6, 5, ..., -8. The box is above the fire row (top + 15 <= 45) from frame 6 to 9 while it
  // crosses x 60..74; it is inside the floor (row 4, y 60) at frame 20 and lands at 67.5 - 16.
  const auto l = kong_layout(kong_text(kFirePit));
  const int32_t R = kKongRight;
  std::vector<Expect> f = {{R, 29.5f, 52.5f, 0, 0},
                           {R, 36.5f, 52.5f, 0, 0},
                           {R, 43.5f, 52.5f, 0, 0},
                           {kKongJump, 43.5f, 45.5f, 1, 0}};
  const float ys[] = {39.5f, 34.5f, 30.5f, 27.5f, 25.5f, 24.5f, 24.5f, 25.5f,
                      27.5f, 30.5f, 34.5f, 39.5f, 45.5f, 52.5f, 60.5f, 51.5f};
  // Frame 20's move right is undone: the box (y 60.5, top 53) is inside the floor until the
  // landing that same frame resolves it.
  for (int k = 0; k < 16; ++k)
    f.push_back({R, 43.5f + 7.0f * std::min(k + 1, 15), ys[k], k < 15 ? 1 : 0, 0});
  const KongBody b = play(l, f, kong_spawn(l));
  EXPECT_EQ(b.jumping, 0);
  // Standing still afterwards changes nothing.
  KongBody still = b;
  EXPECT_EQ(kong_frame(l, KongParams{}, still, kKongStay), kKongRunning);
  EXPECT_EQ(still.y, 51.5f);
}

// An upper floor (row 4) with a two-cell gap at columns 3-4 (x 45..74), a bottom floor (row 7,
// y 105..119) and, in some scenes, something in the gap's shaft at row 6.
std::vector<std::string> gap_map(char shaft) {
  std::string row6 = "B.............PB";
  row6[3] = row6[4] = shaft;
  return {"BBBBBBBBBBBBBBBB",
          "B..............B",
          "B..............B",
          "BS.............B",
          "B##..##########B",
          "B..............B",
          row6,
          "BBBBBBBBBBBBBBBB"};
}

// Five presses of right from the start (x 22.5): the fifth puts the box at 50..64, over the gap
// only. That frame finds nothing below: the fall starts and ends the frame with speed -1, y
// unchanged.
std::vector<Expect> walk_to_the_gap() {
  const int32_t R = kKongRight;
  return {{R, 29.5f, 52.5f, 0, 0},
          {R, 36.5f, 52.5f, 0, 0},
          {R, 43.5f, 52.5f, 0, 0},
          {R, 50.5f, 52.5f, 0, 0},
          {R, 57.5f, 52.5f, 1, 0}};
}

TEST(MonsterKongScenario, DropThroughAGapOntoTheFloorBelow) {
  // From frame 6 the player falls 1, 2, 3, ... px per frame (8 at most): y 53.5, 55.5, 58.5,
  // 62.5, 67.5, 73.5, 80.5, 88.5, 96.5, 104.5. At 104.5 (frame 15) the box 97..111 has entered
  // the bottom floor; frame 16 finds it there and lands at 112.5 - 16 = 96.5.
  const auto l = kong_layout(kong_text(gap_map('.')));
  std::vector<Expect> f = walk_to_the_gap();
  const float ys[] = {53.5f, 55.5f, 58.5f, 62.5f, 67.5f, 73.5f, 80.5f, 88.5f, 96.5f, 104.5f};
  for (float y : ys) f.push_back({kKongStay, 57.5f, y, 1, 0});
  f.push_back({kKongStay, 57.5f, 96.5f, 0, 0});  // frame 16: the landing
  const KongBody b = play(l, f, kong_spawn(l));
  EXPECT_EQ(b.jumping, 0);
  EXPECT_EQ(b.speed, -8.0f);  // a landing keeps the speed; the next jump sets it
  KongBody still = b;
  EXPECT_EQ(kong_frame(l, KongParams{}, still, kKongStay), kKongRunning);
  EXPECT_EQ(still.y, 96.5f);
  EXPECT_EQ(still.jumping, 0);
}

TEST(MonsterKongScenario, WalkOffALedgeIntoAFirePit) {
  // Fire fills the shaft at row 6 (y 90..104). The fall of the scene above reaches y 88.5 at
  // frame 13 (box 81..95): it touches the fire, and the player burns in that frame. (Were the
  // fall to start a frame later, the box would reach the fire only at frame 14.)
  const auto l = kong_layout(kong_text(gap_map('F')));
  std::vector<Expect> f = walk_to_the_gap();
  const float ys[] = {53.5f, 55.5f, 58.5f, 62.5f, 67.5f, 73.5f, 80.5f};
  for (float y : ys) f.push_back({kKongStay, 57.5f, y, 1, 0});
  f.push_back({kKongStay, 57.5f, 88.5f, 1, kKongBurnt});  // frame 13
  play(l, f, kong_spawn(l));
}

TEST(MonsterKongScenario, StompAMonsterFromAbove) {
  // A monster in the shaft (row 6, column 3, centre y 97.5). The falling box first overlaps it
  // at frame 13 (y 88.5, box 81..95): 88.5 + 7 < 97.5, so it is removed; the player falls on
  // and lands at frame 16.
  auto rows = gap_map('.');
  rows[6][3] = 'M';
  const auto lm = kong_layout(kong_text(rows));
  KongBody b = kong_spawn(lm);
  ASSERT_EQ(b.alive, 1u);
  std::vector<Expect> f = walk_to_the_gap();
  const float ys[] = {53.5f, 55.5f, 58.5f, 62.5f, 67.5f, 73.5f, 80.5f};
  for (float y : ys) f.push_back({kKongStay, 57.5f, y, 1, 0});
  b = play(lm, f, b);
  EXPECT_EQ(b.alive, 1u);  // not yet touched at frame 12
  b = play(lm, {{kKongStay, 57.5f, 88.5f, 1, 0}}, b);
  EXPECT_EQ(b.alive, 0u);  // gone at frame 13
  b = play(lm,
           {{kKongStay, 57.5f, 96.5f, 1, 0},
            {kKongStay, 57.5f, 104.5f, 1, 0},
            {kKongStay, 57.5f, 96.5f, 0, 0}},
           b);
  EXPECT_EQ(b.alive, 0u);
}

TEST(MonsterKongScenario, TouchAMonsterFromTheSideAndDie) {
  // Monster at column 4 (box 60..74, centre y 52.5): the fifth press of right overlaps it with
  // the player's centre level with the monster's, so the player dies and the monster stays.
  const auto l = kong_layout(kong_text({"BBBBBBBBBBBBBBBB", "B..............B", "B..............B",
                                        "BS..M.........PB", "BBBBBBBBBBBBBBBB"}));
  const int32_t R = kKongRight;
  const KongBody b = play(l,
                          {{R, 29.5f, 52.5f, 0, 0},
                           {R, 36.5f, 52.5f, 0, 0},
                           {R, 43.5f, 52.5f, 0, 0},
                           {R, 50.5f, 52.5f, 0, 0},
                           {R, 57.5f, 52.5f, 0, kKongCaught}},
                          kong_spawn(l));
  EXPECT_EQ(b.alive, 1u);
}

// A two-cell ladder (columns 5-6, x 75..104) from row 7 up through the floor (row 4) to row 3.
const std::vector<std::string> kLadder = {
    "BBBBBBBBBBBBBBBB", "B..............B", "B..............B",
    "B....HH.......PB", "B####HH#########", "B....HH........B",
    "B....HH........B", "B...SHH........B", "BBBBBBBBBBBBBBBB"};

// Three presses of right put the box at 81..95, inside the ladder. "up" there jumps (a wall is
// below, the box touches a ladder): y 105.5. From the next frame on the probe finds the ladder
// of row 7 (centre 112.5 >= 105.5) and no wall: on the ladder, each "up" climbs 3.5 px.
std::vector<Expect> onto_the_ladder(int climbs) {
  const int32_t R = kKongRight, U = kKongUp;
  std::vector<Expect> f = {{R, 74.5f, 112.5f, 0, 0},
                           {R, 81.5f, 112.5f, 0, 0},
                           {R, 88.5f, 112.5f, 0, 0},
                           {U, 88.5f, 105.5f, 1, 0}};
  for (int k = 5; k < 5 + climbs; ++k) f.push_back({U, 88.5f, 102.0f - 3.5f * (k - 5), 0, 0});
  return f;
}

TEST(MonsterKongScenario, ClimbALadderToTheFloorAbove) {
  // Nineteen climbs (frames 5-23) reach y 39; frame 24's climb would leave the ladders and is
  // undone. Four presses of right walk off the top; the ladder flag is taken at the start of a
  // frame, so the player still holds on at frame 28 and is let go at frame 29: nothing below,
  // the fall starts (y 39, speed -1), then 40, 42, 45, 49, 54; at 54 (frame 34) the box 47..61
  // has entered the upper floor (row 4, y 60), and frame 35 lands at 67.5 - 16 = 51.5.
  const auto l = kong_layout(kong_text(kLadder));
  const int32_t R = kKongRight, U = kKongUp, S = kKongStay;
  std::vector<Expect> f = onto_the_ladder(19);
  f.push_back({U, 88.5f, 39.0f, 0, 0});  // frame 24: would leave the ladder, undone
  f.push_back({R, 95.5f, 39.0f, 0, 0});
  f.push_back({R, 102.5f, 39.0f, 0, 0});
  f.push_back({R, 109.5f, 39.0f, 0, 0});
  f.push_back({R, 116.5f, 39.0f, 0, 0});  // box 109..123: off the ladder, still holding on
  const float ys[] = {39.0f, 40.0f, 42.0f, 45.0f, 49.0f, 54.0f};
  for (float y : ys) f.push_back({S, 116.5f, y, 1, 0});
  f.push_back({S, 116.5f, 51.5f, 0, 0});  // frame 35: the landing
  const KongBody b = play(l, f, kong_spawn(l));
  EXPECT_EQ(b.on_ladder, 0);
}

TEST(MonsterKongScenario, StepOffALadderIntoAFall) {
  // Three climbs (frames 5-7: y 102, 98.5, 95), then right four times: x 95.5, 102.5, 109.5,
  // 116.5. Frame 11 starts with the box at 102..116, still over the ladder's column 6, so the
  // player holds on; frame 12 finds no ladder below (box 109..123) and lets go: the fall starts
  // at y 95 with speed -1, then 96, 98, 101, 105, 110, 116. At 116 (frame 18) the box 109..123
  // has entered the boundary floor (row 8, y 120), and frame 19 lands at 127.5 - 16 = 111.5.
  const auto l = kong_layout(kong_text(kLadder));
  const int32_t R = kKongRight, S = kKongStay;
  std::vector<Expect> f = onto_the_ladder(3);
  for (int k = 1; k <= 4; ++k) f.push_back({R, 88.5f + 7.0f * k, 95.0f, 0, 0});
  const float ys[] = {95.0f, 96.0f, 98.0f, 101.0f, 105.0f, 110.0f, 116.0f};
  for (float y : ys) f.push_back({S, 116.5f, y, 1, 0});
  f.push_back({S, 116.5f, 111.5f, 0, 0});  // frame 19: the landing
  KongBody b = kong_spawn(l);
  b = play(l, f, b);
  EXPECT_EQ(b.on_ladder, 0);
  EXPECT_EQ(b.jumping, 0);
}

TEST(MonsterKongScenario, ReachThePrincessThroughTheBatchEnv) {
  // Princess at column 5: box x 73..90 (18 wide), y 41..63. The 7th press of right puts the
  // player's box at 64..78: +1 and terminated, cause "win". With action repeat 4 that is the
  // 3rd frame of the 2nd step.
  const auto path = write_temp_file(
      "princess.csv", kong_text({"BBBBBBBBBBBBBBBB", "B..............B", "B..............B",
                                 "BS...P.........B", "BBBBBBBBBBBBBBBB"}));
  for (int repeat : {1, 4}) {
    auto env = make_kong(1, {{"maps", {path}}, {"obs", "grid"}, {"action_repeat", repeat}});
    env->reset(uint64_t{0});
    const int steps = repeat == 1 ? 7 : 2;
    for (int t = 1; t <= steps; ++t) {
      env->step(std::vector<int32_t>{kKongRight});
      const bool last = t == steps;
      EXPECT_EQ(env->reward()[0], last ? 1.0f : 0.0f) << repeat << " " << t;
      EXPECT_EQ(env->terminated()[0], last ? 1 : 0) << repeat << " " << t;
    }
    EXPECT_EQ(env->info("cause")[0], kKongWin);
    EXPECT_EQ(kong_state(*env).x[0], 22.5f + 7.0f * 7);
  }
}

TEST(MonsterKongScenario, ReferencePresetEndsAnEpisodeAfter2001Frames) {
  // The reference game ends an episode once its frame count passes 2,000. Standing still on the
  // fire-pit map never ends one otherwise. Repeat 1: step 2001 is the last; repeat 4: step 501
  // plays frame 2001 only, so 500 * 4 + 1 frames in all. The step limit still applies when it
  // comes first, and max_episode_frames 0 (the "ple" preset's default) turns the frame limit off.
  const auto path = write_temp_file("standing.csv", kong_text(kFirePit));
  struct Case {
    nlohmann::json config;
    int last_step;
  };
  const std::vector<Case> cases = {
      {{{"action_repeat", 1}, {"max_episode_steps", 5000}}, 2001},
      {{{"action_repeat", 4}}, 501},
      {{{"action_repeat", 3}}, 667},  // 666 * 3 = 1998 frames, then 3 more
      {{{"action_repeat", 4}, {"max_episode_steps", 300}}, 300},
      {{{"action_repeat", 4}, {"max_episode_frames", 0}, {"max_episode_steps", 700}}, 700},
      {{{"preset", "ple"}, {"action_repeat", 4}, {"max_episode_steps", 900}}, 900},
  };
  for (const auto& c : cases) {
    SCOPED_TRACE(c.config.dump());
    nlohmann::json config = c.config;
    config["maps"] = {path};
    config["obs"] = "grid";
    auto env = make_kong(1, config);
    // The spec reports the limit that applies, frames or steps (a client bootstraps on it).
    EXPECT_EQ(env->spec().max_episode_steps, c.last_step);
    env->reset(uint64_t{0});
    for (int t = 1; t <= c.last_step; ++t) {
      env->step(std::vector<int32_t>{kKongStay});
      const bool last = t == c.last_step;
      ASSERT_EQ(env->truncated()[0], last ? 1 : 0) << "step " << t;
      ASSERT_EQ(env->terminated()[0], 0) << "step " << t;
    }
    EXPECT_EQ(env->episode_length()[0], c.last_step);
  }
}

TEST(MonsterKongScenario, AWinOnTheLastFrameIsTerminatedAndTruncated) {
  // The princess map above: the 7th press of right wins. 1,994 frames of standing still and 7
  // presses of right end on frame 2,001 with both the win and the time limit.
  const auto path = write_temp_file(
      "princess_late.csv", kong_text({"BBBBBBBBBBBBBBBB", "B..............B", "B..............B",
                                      "BS...P.........B", "BBBBBBBBBBBBBBBB"}));
  auto env = make_kong(
      1, {{"maps", {path}}, {"obs", "grid"}, {"action_repeat", 1}, {"max_episode_steps", 5000}});
  env->reset(uint64_t{0});
  for (int t = 1; t <= 2001; ++t) {
    env->step(std::vector<int32_t>{t <= 1994 ? kKongStay : kKongRight});
    ASSERT_EQ(env->terminated()[0], t == 2001 ? 1 : 0) << "step " << t;
    ASSERT_EQ(env->truncated()[0], t == 2001 ? 1 : 0) << "step " << t;
  }
  EXPECT_EQ(env->reward()[0], 1.0f);
  EXPECT_EQ(env->info("cause")[0], kKongWin);
}

TEST(MonsterKongScenario, DeathPenaltyAndWinRewardAreConfigurable) {
  const auto path = write_temp_file("fire.csv", kong_text(kFirePit));
  auto env = make_kong(1, {{"maps", {path}}, {"obs", "grid"}, {"death_reward", -1.0}});
  env->reset(uint64_t{0});
  env->step(std::vector<int32_t>{kKongRight});  // frames 1-4
  env->step(std::vector<int32_t>{kKongRight});  // frame 5 burns
  EXPECT_EQ(env->reward()[0], -1.0f);
  EXPECT_EQ(env->terminated()[0], 1);
  EXPECT_EQ(env->info("cause")[0], kKongBurnt);
}

TEST(MonsterKongScenario, MirroredMapGivesTheMirroredTrajectory) {
  // FM: on the mirror image, with left and right swapped, x becomes 16 * 15 - x and everything
  // else is equal, frame for frame (x stays on half pixels, so truncation mirrors exactly).
  for (const auto& name : shipped_kong_maps()) {
    SCOPED_TRACE(name);
    const KongMap map = load_kong_map(find_map_file(name));
    const KongLayout a = build_kong_layout(map, false), m = build_kong_layout(map, true);
    const KongParams p;
    KongBody ba = kong_spawn(a, p), bm = kong_spawn(m, p);
    const float width = static_cast<float>(map.cols * kKongCell);
    for (uint32_t t = 0; t < 400; ++t) {
      CounterRng rng(7, 0, t, RngStream::Policy);
      const auto action = static_cast<int32_t>(rng.uniform_int(kKongNumActions));
      const int32_t swapped = action == kKongLeft    ? kKongRight
                              : action == kKongRight ? kKongLeft
                                                     : action;
      const int32_t ca = kong_frame(a, p, ba, action), cm = kong_frame(m, p, bm, swapped);
      ASSERT_EQ(bm.x, width - ba.x) << t;
      ASSERT_EQ(bm.y, ba.y) << t;
      ASSERT_EQ(bm.speed, ba.speed) << t;
      ASSERT_EQ(bm.jumping, ba.jumping) << t;
      ASSERT_EQ(bm.on_ladder, ba.on_ladder) << t;
      ASSERT_EQ(cm, ca) << t;
      if (ca != kKongRunning) break;
    }
  }
}

}  // namespace
}  // namespace shoal
