// How evaluation episodes end: a3c::evaluate_episodes reads the ended episode's info "cause"
// (after SameStep's reset, from final_info) and the time limit, and count_ends tallies them. An
// untrained policy on small maps where only one kind of end is possible besides the time limit:
// every episode must be counted once, under the end its map allows.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "envs/monster_kong/codes.h"
#include "learners/a3c/evaluate.h"
#include "learners/a3c/trainer.h"

namespace shoal::a3c {
namespace {

// A two-row map over one floor: `upper` and `lower` are the ten inner cells of each row (codes
// such as fire 12, a monster 11, the princess 20, the player 21), inside the boundary.
std::string write_map(const std::string& name, const std::string& upper, const std::string& lower) {
  const auto path = std::filesystem::temp_directory_path() / ("shoal_eval_" + name + ".csv");
  std::ofstream f(path);
  f << "9,9,9,9,9,9,9,9,9,9,9,9\n"
    << "9," << upper << ",9\n"
    << "9," << lower << ",9\n"
    << "9,1,1,1,1,1,1,1,1,1,1,9\n"
    << "9,9,9,9,9,9,9,9,9,9,9,9\n";
  return path.string();
}

// Every map needs a princess: where one must not be reached, she sits walled in at the top right.
const char* const kWalledPrincess = "0,0,0,0,0,0,0,0,1,20";

std::vector<EpisodeOutcome> play(const std::string& map, std::int64_t cap, std::int64_t episodes) {
  const auto cfg =
      parse_a3c_config(a3c_preset("mlp", {{"workers", 1},
                                          {"envs_per_worker", 4},
                                          {"hidden", 16},
                                          {"mlp_hidden", 16},
                                          {"icm_hidden", 16},
                                          {"eval_action_repeat", 0},
                                          {"eval_max_episode_steps", 0},
                                          {"env", {{"maps", {map}}, {"max_episode_steps", cap}}}}));
  Trainer t(cfg);
  return evaluate_episodes(cfg, t.params(), eval_env_config(cfg), episodes, 11);
}

// 200 episodes of at most 40 actions on the map: every outcome's flags agree with its cause,
// and the tally has only `end` (one of EpisodeEnds' counters) and time limits, some of `end`.
void expect_only(const std::string& map, std::int64_t EpisodeEnds::*end) {
  constexpr std::int64_t kCap = 40, kEpisodes = 200;
  const auto out = play(map, kCap, kEpisodes);
  ASSERT_EQ(static_cast<std::int64_t>(out.size()), kEpisodes);
  for (const EpisodeOutcome& o : out) {
    EXPECT_EQ(o.success, o.cause == kKongWin);
    EXPECT_EQ(o.timed_out, o.cause == kKongRunning);
    // A win or death on the last action is terminated, not timed out.
    if (o.timed_out) {
      EXPECT_EQ(o.length, kCap);
    }
    EXPECT_LE(o.length, kCap);
  }
  const EpisodeEnds e = count_ends(out);
  EXPECT_GT(e.*end, 0);
  EXPECT_EQ(e.*end + e.time_limit, kEpisodes);
}

TEST(A3cEvaluate, FireMapEndsInFireOrTheTimeLimit) {
  expect_only(write_map("fire", kWalledPrincess, "21,0,0,12,12,12,0,0,1,1"), &EpisodeEnds::fire);
}

TEST(A3cEvaluate, MonsterMapEndsByAMonsterOrTheTimeLimit) {
  expect_only(write_map("monster", kWalledPrincess, "21,0,0,11,0,0,0,0,1,1"),
              &EpisodeEnds::monster);
}

TEST(A3cEvaluate, PrincessMapEndsInWinsOrTheTimeLimit) {
  expect_only(write_map("princess", "0,0,0,0,0,0,0,0,0,0", "21,0,0,20,0,0,0,0,0,0"),
              &EpisodeEnds::won);
}

}  // namespace
}  // namespace shoal::a3c
