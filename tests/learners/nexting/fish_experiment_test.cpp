// The learning fish: the episode bookkeeping around NextStep autoreset, thread independence,
// and the greedy policy.
#include "learners/nexting/fish_experiment.h"

#include <gtest/gtest.h>

#include <cstring>
#include <deque>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/text_file.h"

namespace shoal {
namespace {

// Fewest moves from any start cell to the goal, by a breadth-first search over the map text
// itself (not the env's transition table). By hand on maps/fish_maze.txt, (row, column): the
// start (2,2) is 15 moves from the goal (7,8): down to (4,2), right to (4,4), up to (2,4),
// right to (2,6), down to (5,6), right to (5,8), down to (7,8) = 2 + 2 + 2 + 2 + 3 + 2 + 2.
// The other starts are 16 or 17 moves away.
int shortest_path_from_any_start(const std::string& map_text) {
  std::vector<std::string> rows;
  std::istringstream in(map_text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line[0] != ';') rows.push_back(line);
  const auto open = [&](int r, int c) {
    return r >= 0 && r < static_cast<int>(rows.size()) && c >= 0 &&
           c < static_cast<int>(rows[r].size()) && rows[r][c] != '#';
  };
  std::vector<std::vector<int>> dist(rows.size(), std::vector<int>(rows[0].size(), -1));
  std::deque<std::pair<int, int>> queue;
  for (int r = 0; r < static_cast<int>(rows.size()); ++r)
    for (int c = 0; c < static_cast<int>(rows[r].size()); ++c)
      if (rows[r][c] == 'S') {
        dist[r][c] = 0;
        queue.push_back({r, c});
      }
  while (!queue.empty()) {
    const auto [r, c] = queue.front();
    queue.pop_front();
    if (rows[r][c] == 'G') return dist[r][c];
    for (const auto& [dr, dc] : {std::pair{-1, 0}, {1, 0}, {0, -1}, {0, 1}})
      if (open(r + dr, c + dc) && dist[r + dr][c + dc] < 0) {
        dist[r + dr][c + dc] = dist[r][c] + 1;
        queue.push_back({r + dr, c + dc});
      }
  }
  return -1;
}

FishSchool::Options options(int threads) {
  FishSchool::Options o;
  o.td = seed_fish_methods()[0].td;
  o.num_fish = 64;
  o.seed = 5;
  o.trials = 2;
  o.parallel = {threads, 0, false};
  return o;
}

TEST(FishSchool, OneAndTwoThreadsGiveTheSameFish) {
  FishSchool one(options(1)), two(options(2));
  int steps = 0;
  while (!one.done()) {
    one.step();
    two.step();
    ++steps;
    ASSERT_LT(steps, 5000);
  }
  EXPECT_TRUE(two.done());
  EXPECT_EQ(one.errors(), two.errors());
  EXPECT_EQ(one.lengths(), two.lengths());
  for (int64_t i = 0; i < one.num_fish(); ++i)
    ASSERT_EQ(std::memcmp(one.learner().weights(i).data(), two.learner().weights(i).data(),
                          one.learner().weights(i).size_bytes()),
              0);
}

TEST(FishSchool, TrialsEndAtTheGoalWithClearTracesAndNoGoalValue) {
  const int shortest = shortest_path_from_any_start(read_text_file(find_map_file("fish_maze.txt")));
  ASSERT_EQ(shortest, 15);  // the hand count above
  FishSchool school(options(2));
  while (!school.done()) school.step();
  const FishView& view = school.view();
  int32_t goal = -1;
  for (int64_t k = 0; k < view.cells() * kMazeMoves; ++k)
    if (view.goal[k]) goal = view.next[k];
  ASSERT_GE(goal, 0);
  for (int64_t i = 0; i < school.num_fish(); ++i) {
    // With a 1000-step limit every fish of this maze finds the exit.
    EXPECT_TRUE(school.reached_goal()[i * 2] && school.reached_goal()[i * 2 + 1]) << i;
    // The goal is terminal: never a current state, so its weights stay 0, and the last
    // transition of a trial cleared the traces.
    const auto w = school.learner().weights(i);
    const auto e = school.learner().traces(i);
    const int64_t n = school.learner().num_features();
    for (int64_t p = 0; p < school.learner().num_predictions(); ++p)
      EXPECT_EQ(w[p * n + school.feature_of_cell()[goal]], 0.0f);
    for (float x : e) ASSERT_EQ(x, 0.0f);
    // The episode length counts the moves: at least the maze's shortest path from any start.
    EXPECT_GE(school.lengths()[i * 2], shortest);
    EXPECT_GE(school.lengths()[i * 2 + 1], shortest);
  }
}

TEST(FishPolicy, CombineWeights) {
  const std::vector<float> g{0.0f, 0.5f, 0.9f};
  EXPECT_EQ(combine_weights(g, ValueCombine::Mean),
            (std::vector<float>{1 / 3.f, 1 / 3.f, 1 / 3.f}));
  EXPECT_EQ(combine_weights(g, ValueCombine::Longest), (std::vector<float>{0, 0, 1}));
  const auto n = combine_weights(g, ValueCombine::Normalized);
  EXPECT_FLOAT_EQ(n[0], 1 / 3.f);
  EXPECT_FLOAT_EQ(n[1], 0.5f / 3.f);
  EXPECT_THROW(parse_value_combine("median"), ConfigError);
}

// The greedy choice on a hand-set value table: the fish moves to the best open neighbour.
TEST(FishPolicy, MovesToBestOpenNeighbour) {
  FishSchool::Options o = options(1);
  o.num_fish = 1;
  o.td.gammas = {0.5f};
  FishSchool school(o);
  const FishView& view = school.view();
  // Find a cell with at least two open neighbours and raise one of them.
  for (int32_t c = 0; c < view.cells(); ++c) {
    std::vector<int> open;
    for (int a = 0; a < kMazeMoves; ++a)
      if (view.next[c * kMazeMoves + a] != c) open.push_back(a);
    if (open.size() < 2) continue;
    TdConfig td;
    td.gammas = {0.5f};
    td.num_features = view.cells();
    TdAgentBatch learner(td, 1);
    const int best = open[1];
    learner.weights(0)[view.next[c * kMazeMoves + best]] = 2.0f;
    std::vector<int32_t> identity(view.cells());
    for (std::size_t k = 0; k < identity.size(); ++k) identity[k] = static_cast<int32_t>(k);
    const std::vector<float> w{1.0f};
    std::vector<int32_t> cell{c}, action{-1};
    const std::vector<uint64_t> seed{1};
    const std::vector<uint32_t> zero{0};
    fish_greedy_actions(view, learner, w, identity, cell, seed, zero, zero, action,
                        ValueLookahead::Cell);
    EXPECT_EQ(action[0], best) << "cell " << c;
    // Rated by the move (r + gamma v), the raised cell still wins unless the goal is adjacent.
    fish_greedy_actions(view, learner, w, identity, cell, seed, zero, zero, action,
                        ValueLookahead::Step);
    bool goal_adjacent = false;
    for (int a : open) goal_adjacent |= view.goal[c * kMazeMoves + a] != 0;
    if (goal_adjacent) {
      EXPECT_NE(view.goal[c * kMazeMoves + action[0]], 0) << "cell " << c;
    } else {
      EXPECT_EQ(action[0], best) << "cell " << c;
    }
  }
}

}  // namespace
}  // namespace shoal
