// GameBuffer::sample on hand-built games whose image ids encode (game, position): every sampled
// subsequence is recognised and checked step by step against the game it came from: the
// observations, the actions before them, the goal label (1 only on the final observation of a
// game that reached its goal), the weights of real steps and the cleared padding.
#include "learners/world_model/games.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <map>
#include <set>
#include <vector>

#include "core/error.h"

namespace shoal::wm {
namespace {

constexpr std::int64_t kHMax = 4;

// Game g of length L: image of position t is 100 g + t, action before position t is
// (g + t) % 4, the goal image 900 + g.
Game make_game(std::int32_t g, std::int32_t length, bool reached) {
  Game game;
  for (std::int32_t t = 0; t <= length; ++t) {
    game.images.push_back(100 * g + t);
    game.digits.push_back(t % 10);
    if (t > 0) game.actions.push_back((g + t) % 4);
  }
  game.goal_image = 900 + g;
  game.goal_digit = 0;
  game.reached = reached;
  return game;
}

// Lengths 3 (reached), 2 (cut at the step limit), 1 (reached), 6 (cut).
std::vector<Game> hand_built_games() {
  return {make_game(0, 3, true), make_game(1, 2, false), make_game(2, 1, true),
          make_game(3, 6, false)};
}

TEST(GameBuffer, SampleLabelsOffsetsAndPaddingMatchTheGames) {
  const auto games = hand_built_games();
  GameBuffer buffer(10);
  buffer.add(games);
  SequenceBatch batch;
  // A larger batch first, so stale values would show in the padding of the next.
  batch.resize(4000, kHMax);
  std::fill(batch.obs.begin(), batch.obs.end(), 7);
  std::fill(batch.goal.begin(), batch.goal.end(), 1.0f);
  std::fill(batch.weight.begin(), batch.weight.end(), 1.0f);
  std::fill(batch.actions.begin(), batch.actions.end(), 3);
  const std::int64_t n = 2000;
  buffer.sample(n, kHMax, 3, 0, batch);
  ASSERT_EQ(batch.size, n);
  ASSERT_EQ(batch.steps, kHMax);
  ASSERT_EQ(batch.obs.size(), static_cast<std::size_t>(n * (kHMax + 1)));

  std::map<std::int32_t, std::int64_t> per_game;
  std::set<std::pair<std::int32_t, std::int32_t>> starts_seen;
  std::set<std::pair<std::int32_t, std::int64_t>> real_lengths_seen;  // (game 3 start 0, real)
  std::int64_t positives = 0;
  for (std::int64_t b = 0; b < n; ++b) {
    const std::int32_t first = batch.obs[b * (kHMax + 1)];
    const std::int32_t g = first / 100, start = first % 100;
    ASSERT_GE(g, 0);
    ASSERT_LT(g, 4);
    const Game& game = games[g];
    ASSERT_LT(start, game.length()) << "a start must have a transition after it";
    EXPECT_EQ(batch.goal_image[b], 900 + g);
    ++per_game[g];
    starts_seen.insert({g, start});
    // Real steps: a prefix of at least one step, never past the game's end.
    std::int64_t real = 0;
    while (real < kHMax && batch.weight[b * kHMax + real] > 0) ++real;
    ASSERT_GE(real, 1);
    EXPECT_LE(real, game.length() - start);
    if (g == 3 && start == 0) real_lengths_seen.insert({g, real});
    for (std::int64_t j = 1; j <= kHMax; ++j) {
      const std::int64_t s = b * kHMax + j - 1;
      if (j <= real) {
        const std::int64_t t = start + j;
        EXPECT_EQ(batch.obs[b * (kHMax + 1) + j], 100 * g + t);
        EXPECT_EQ(batch.actions[s], (g + t) % 4) << "the action taken before o_{t+j}";
        EXPECT_EQ(batch.weight[s], 1.0f);
        // Hand rule: the label is 1 exactly on the last observation of a reached game.
        const bool goal = game.reached && t == game.length();
        EXPECT_EQ(batch.goal[s], goal ? 1.0f : 0.0f) << "game " << g << " position " << t;
        positives += goal;
      } else {
        EXPECT_EQ(batch.obs[b * (kHMax + 1) + j], -1) << "padded observation";
        EXPECT_EQ(batch.weight[s], 0.0f);
        EXPECT_EQ(batch.goal[s], 0.0f);
        EXPECT_EQ(batch.actions[s], 0);
      }
    }
  }
  // Games uniformly (500 expected each; 5 standard deviations is about 97).
  for (std::int32_t g = 0; g < 4; ++g) EXPECT_NEAR(per_game[g], 500, 100) << "game " << g;
  // Every start of every game, and every length 1..4 from the start of the long game.
  EXPECT_EQ(starts_seen.size(), 3u + 2u + 1u + 6u);
  EXPECT_EQ(real_lengths_seen.size(), 4u);
  // Positives: only games 0 and 2 reach the goal. Game 2 (length 1) always ends at its goal;
  // game 0 does from start s with length >= 3 - s.
  EXPECT_GT(positives, 500);
  EXPECT_EQ(batch.valid_steps(),
            std::count_if(batch.weight.begin(), batch.weight.begin() + n * kHMax,
                          [](float w) { return w > 0; }));
}

TEST(GameBuffer, SampleIsAPureFunctionOfSeedAndIndex) {
  GameBuffer buffer(10);
  buffer.add(hand_built_games());
  SequenceBatch a, b, c;
  buffer.sample(64, kHMax, 3, 5, a);
  buffer.sample(64, kHMax, 3, 5, b);
  buffer.sample(64, kHMax, 3, 6, c);
  EXPECT_EQ(a.obs, b.obs);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_EQ(a.weight, b.weight);
  EXPECT_NE(a.obs, c.obs);
}

TEST(GameBuffer, KeepsTheMostRecentGames) {
  GameBuffer buffer(3);
  auto games = hand_built_games();
  buffer.add(games);
  ASSERT_EQ(buffer.size(), 3);
  EXPECT_EQ(buffer.game(0).goal_image, 901);
  EXPECT_EQ(buffer.game(2).goal_image, 903);
  SequenceBatch batch;
  buffer.sample(200, kHMax, 1, 0, batch);
  for (std::int64_t b = 0; b < batch.size; ++b) EXPECT_NE(batch.goal_image[b], 900);
}

TEST(GameBuffer, EmptyBufferIsAnError) {
  GameBuffer buffer(3);
  SequenceBatch batch;
  EXPECT_THROW(buffer.sample(1, kHMax, 1, 0, batch), InvalidArgument);
}

}  // namespace
}  // namespace shoal::wm
