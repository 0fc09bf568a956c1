// Every shipped Monster Kong map is solvable: a breadth-first search over the real step
// function (agent steps with the default action repeat of 4) finds a shortest winning action
// sequence, which is then replayed through the batch env.
#include <gtest/gtest.h>

#include <bit>
#include <cstdio>
#include <deque>
#include <map>
#include <string>
#include <unordered_map>

#include "batch_envs/kong_env_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

struct Key {
  uint32_t x, y, speed, flags;
  bool operator==(const Key&) const = default;
};
struct KeyHash {
  std::size_t operator()(const Key& k) const {
    uint64_t h = k.x * 0x9E3779B97F4A7C15ull;
    h ^= k.y + 0x632BE59BD9B4E019ull + (h << 6) + (h >> 2);
    h ^= k.speed + (h << 6) + (h >> 2);
    h ^= k.flags + (h << 6) + (h >> 2);
    return h;
  }
};
Key key_of(const KongBody& b) {
  return {
      std::bit_cast<uint32_t>(b.x), std::bit_cast<uint32_t>(b.y), std::bit_cast<uint32_t>(b.speed),
      static_cast<uint32_t>(b.jumping) | static_cast<uint32_t>(b.on_ladder) << 1 | b.alive << 2};
}

// Shortest winning sequence from the map's start, or empty if none within the bounds.
std::vector<int32_t> solve(const KongLayout& l, const KongParams& p, std::size_t max_states) {
  struct Node {
    KongBody body;
    int64_t parent;
    int32_t action;
  };
  std::vector<Node> nodes{{kong_spawn(l, p), -1, -1}};
  std::unordered_map<Key, bool, KeyHash> seen{{key_of(nodes[0].body), true}};
  for (std::size_t head = 0; head < nodes.size() && nodes.size() < max_states; ++head) {
    for (int32_t a = 0; a < kKongNumActions; ++a) {
      KongBody b = nodes[head].body;
      int32_t cause = kKongRunning;
      const StepResult r = kong_agent_step(l, p, b, a, cause);
      if (r.terminated && cause != kKongWin) continue;
      // Below the map nothing can happen any more (the reference never kills a faller).
      if (!r.terminated && b.y > static_cast<float>((l.rows + 1) * kKongCell)) continue;
      if (!seen.emplace(key_of(b), true).second) continue;
      nodes.push_back({b, static_cast<int64_t>(head), a});
      if (r.terminated) {
        std::vector<int32_t> path;
        for (int64_t n = static_cast<int64_t>(nodes.size()) - 1; nodes[n].parent >= 0;
             n = nodes[n].parent)
          path.insert(path.begin(), nodes[n].action);
        return path;
      }
    }
  }
  return {};
}

// The shortest solutions docs/monster_kong.md lists (agent steps at action repeat 4), so that
// the table cannot drift from the physics: a change of the frame semantics that moves one of
// them fails here and the table is updated with it.
const std::map<std::string, std::size_t> kDocumentedLengths = {
    {"monster_kong/fire_1a.csv", 8},    {"monster_kong/fire_1b.csv", 9},
    {"monster_kong/fire_2a.csv", 9},    {"monster_kong/fire_2b.csv", 16},
    {"monster_kong/fire_3.csv", 9},     {"monster_kong/ladder_1a.csv", 11},
    {"monster_kong/ladder_1b.csv", 20}, {"monster_kong/ladder_2a.csv", 14},
    {"monster_kong/ladder_2b.csv", 25}, {"monster_kong/ladder_3.csv", 27},
    {"monster_kong/target.csv", 25}};

TEST(MonsterKongMaps, EveryShippedMapHasAWinningSequence) {
  const auto names = shipped_kong_maps();
  ASSERT_EQ(names.size(), kDocumentedLengths.size());
  for (const auto& name : names) {
    SCOPED_TRACE(name);
    const KongLayout l = build_kong_layout(load_kong_map(find_map_file(name)), false);
    const auto path = solve(l, KongParams{}, 400000);
    ASSERT_FALSE(path.empty()) << "no winning sequence found";
    std::string text;
    for (int32_t a : path) text += "lrjuds"[a];
    std::printf("[ solvable ] %-28s %3zu agent steps: %s\n", name.c_str(), path.size(),
                text.c_str());
    ::testing::Test::RecordProperty(name, static_cast<int>(path.size()));
    ASSERT_TRUE(kDocumentedLengths.count(name)) << "not in docs/monster_kong.md's table";
    EXPECT_EQ(path.size(), kDocumentedLengths.at(name)) << text;

    // The same actions through the batch env (default action repeat 4) win at the last step.
    auto env = make_kong(1, {{"maps", {name}}, {"obs", "grid"}});
    env->reset(uint64_t{0});
    for (std::size_t t = 0; t < path.size(); ++t) {
      env->step(std::vector<int32_t>{path[t]});
      ASSERT_EQ(env->terminated()[0], t + 1 == path.size() ? 1 : 0) << "step " << t;
    }
    EXPECT_EQ(env->reward()[0], 1.0f);
    EXPECT_EQ(env->info("cause")[0], kKongWin);
  }
}

}  // namespace
}  // namespace shoal
