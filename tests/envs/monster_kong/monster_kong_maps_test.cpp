// Every shipped Monster Kong map is solvable: the breadth-first search over the real step
// function (envs/monster_kong/level_solver.h, agent steps with the default action repeat of 4)
// finds a shortest winning action sequence, which is then replayed through the batch env.
#include <gtest/gtest.h>

#include <cstdio>
#include <map>
#include <string>

#include "envs/monster_kong/kong_env_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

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
    const auto path = kong_solve(l, KongParams{}, {400, 400000}).actions;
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
