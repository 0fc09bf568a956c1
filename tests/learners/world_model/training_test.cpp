// A tiny end-to-end run on the toy glyph game: the loss must fall well below its start and the
// BFS planner must reach the goal far more often than random plans do.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "learners/world_model/evaluate.h"
#include "learners/world_model/trainer.h"
#include "wm_test_util.h"

namespace shoal::wm {
namespace {

// Success rate of uniformly random plans of uniformly random length 1..depth from the env's
// start digits (uniform over 1..9, goal 0): the chance level the planner is compared with.
double random_plan_success(const GameSource& source, int64_t depth) {
  int64_t ok = 0, n = 0;
  for (int32_t start = 1; start <= 9; ++start)
    for (uint32_t trial = 0; trial < 2000; ++trial, ++n) {
      CounterRng rng(17, static_cast<uint32_t>(start), trial, RngStream::Bench);
      const auto len = 1 + static_cast<int64_t>(rng.uniform_int(static_cast<uint32_t>(depth)));
      int32_t d = start;
      for (int64_t t = 0; t < len && d != 0; ++t)
        d = source.next_digit(d, static_cast<int32_t>(rng.uniform_int(4)));
      ok += d == 0;
    }
  return static_cast<double>(ok) / n;
}

TEST(WorldModelTraining, LearnsTheGoalSignalOnAToyGame) {
  const auto dir = testing::write_fixture_dir(testing::make_glyph_set());
  const nlohmann::json c = {{"data_dir", dir},
                            {"ops", "complex"},
                            {"latent", 32},
                            {"channels", 8},
                            {"goal_hidden", 32},
                            {"h_max", 3},
                            {"batch", 32},
                            {"chunk", 16},
                            {"lr", 3e-3},
                            {"initial_games", 100},
                            {"round_subsequences", 3200},
                            {"games_per_round", 20},
                            {"samples", 24000},
                            {"threads", 2},
                            {"eval_every_rounds", 0},
                            {"checkpoint_every_rounds", 0},
                            {"progress", false},
                            {"log", ""},
                            {"checkpoint", ""}};
  Trainer t(parse_config(c));
  GameBuffer held_out(1000);
  held_out.add(t.source().random_games(200, 777));
  SequenceBatch batch;
  held_out.sample(256, 3, 5, 0, batch);
  ParamVector g;
  const double before = t.loss_and_grad(batch, g).loss.total();
  t.run();
  const double after = t.loss_and_grad(batch, g).loss.total();
  EXPECT_LT(after, 0.4 * before) << "before " << before << " after " << after;

  // On the held-out glyphs (the holdout split): images the model never trained on.
  ASSERT_EQ(t.config().split, "holdout");
  const auto eval =
      evaluate_planner(t.model(), t.params().data(), t.eval_source(), 300, 4242, 5, {2, 0});
  const double chance = random_plan_success(t.source(), 5);
  // Chance is about 0.13 for the complex game; a trained model should reach several times that.
  EXPECT_GT(eval.success_rate(), 3 * chance) << "chance " << chance;
  // The games by start distance add up to the whole: the complex game's starts are 1-3 steps
  // from the goal, and a success is never more than the games at its distance.
  int64_t games = 0, successes = 0;
  for (const auto& [d, n, ok] : success_by_distance(eval)) {
    EXPECT_TRUE(d >= 1 && d <= 3) << d;
    EXPECT_LE(ok, n);
    games += n;
    successes += ok;
  }
  EXPECT_EQ(games, 300);
  EXPECT_EQ(successes, eval.successes);
}

// The start distances of the thesis' games (from each start 1-9 to the goal 0), worked by hand:
// linear -1/+1 goes round the ring, complex (+0, +1, x2, x3) as listed; with +2 and x3 an odd
// digit stays odd and never reaches 0 (distance 0), 8 is one +2 away, 6 two, 2 and 4 three.
TEST(WorldModelEvaluation, ShortestDistancesOfTheGames) {
  const auto dir = testing::write_fixture_dir(testing::make_glyph_set());
  const auto distances = [&](const std::string& ops) {
    const GameSource source(ops, dir, 100, 1);
    std::vector<int32_t> d;
    for (int32_t start = 1; start <= 9; ++start) d.push_back(shortest_distance(source, start, 0));
    return d;
  };
  EXPECT_EQ(distances("linear"), (std::vector<int32_t>{1, 2, 3, 4, 5, 4, 3, 2, 1}));
  EXPECT_EQ(distances("linear4"), distances("linear"));
  EXPECT_EQ(distances("complex"), (std::vector<int32_t>{3, 3, 2, 2, 1, 3, 3, 2, 1}));
  EXPECT_EQ(distances("+2,*3"), (std::vector<int32_t>{0, 3, 0, 3, 0, 2, 0, 1, 0}));
}

}  // namespace
}  // namespace shoal::wm
