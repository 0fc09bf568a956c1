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

std::vector<EpisodeOutcome> play(const std::string& map, std::int64_t cap) {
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
  return evaluate_episodes(cfg, t.params(), eval_env_config(cfg), 200, 11);
}

void expect_consistent(const std::vector<EpisodeOutcome>& out, std::int64_t cap) {
  for (const EpisodeOutcome& o : out) {
    EXPECT_EQ(o.success, o.cause == kKongWin);
    EXPECT_EQ(o.timed_out, o.cause == kKongRunning);
    if (o.timed_out) {
      EXPECT_EQ(o.length, cap);
    }
    EXPECT_LE(o.length, cap);
  }
}

TEST(A3cEvaluate, FireMapEndsInFireOrTheTimeLimit) {
  const auto out = play(write_map("fire", kWalledPrincess, "21,0,0,12,12,12,0,0,1,1"), 40);
  expect_consistent(out, 40);
  const EpisodeEnds e = count_ends(out);
  EXPECT_EQ(e.won + e.monster + e.lost, 0);
  EXPECT_GT(e.fire, 0);
  EXPECT_GT(e.time_limit, 0);
  EXPECT_EQ(e.fire + e.time_limit, 200);
}

TEST(A3cEvaluate, MonsterMapEndsByAMonsterOrTheTimeLimit) {
  const auto out = play(write_map("monster", kWalledPrincess, "21,0,0,11,0,0,0,0,1,1"), 40);
  expect_consistent(out, 40);
  const EpisodeEnds e = count_ends(out);
  EXPECT_EQ(e.won + e.fire + e.lost, 0);
  EXPECT_GT(e.monster, 0);
  EXPECT_EQ(e.monster + e.time_limit, 200);
}

TEST(A3cEvaluate, PrincessMapEndsInWinsOrTheTimeLimit) {
  const auto out = play(write_map("princess", "0,0,0,0,0,0,0,0,0,0", "21,0,0,20,0,0,0,0,0,0"), 40);
  expect_consistent(out, 40);
  const EpisodeEnds e = count_ends(out);
  EXPECT_EQ(e.fire + e.monster + e.lost, 0);
  EXPECT_GT(e.won, 0);
  EXPECT_EQ(e.won + e.time_limit, 200);
}

}  // namespace
}  // namespace shoal::a3c
