// Generated Monster Kong levels: every level is proven solvable by the breadth-first search over
// the real step function and the proof replays through the batch env; ids map to levels
// deterministically and mostly to different ones; the shipped maps' features occur in their
// families; level ranges are bit-identical across thread counts; exported files play as the
// generated levels do; bad ranges and knobs are ConfigErrors naming the key.
//
// SHOAL_KONG_LEVEL_CHECK=N checks N ids per family (default 300, the CI size); the documented
// full check is N = 10000 (docs/monster_kong.md, "Generated levels").
#include "envs/monster_kong/levels.h"

#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <string>

#include "core/error.h"
#include "envs/monster_kong/kong_env_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;
using nlohmann::json;

int64_t check_count() {
  const char* v = std::getenv("SHOAL_KONG_LEVEL_CHECK");
  return v ? std::max<int64_t>(1, std::atoll(v)) : 300;
}

// Every id of the check is solvable within the proof bound by the search (kong_level throws
// otherwise), and it is the generator's first completed attempt, so the unverified path of an
// unlimited range gives the same level. Prints the distribution's figures the docs quote.
TEST(MonsterKongLevels, EveryGeneratedLevelIsSolvable) {
  const int64_t n = check_count();
  for (const auto& family : kong_level_families()) {
    SCOPED_TRACE(family);
    const KongLevelKnobs k = kong_family_knobs(family);
    std::set<std::vector<uint8_t>> distinct;
    int64_t redrawn = 0, longest = 0;
    double steps = 0;
    for (int64_t id = 0; id < n; ++id) {
      const auto level = kong_level(k, KongParams{}, id);
      ASSERT_GT(level->solution_steps, 0);
      ASSERT_LE(level->solution_steps, kKongLevelProofSteps);
      redrawn += level->unsolvable;
      EXPECT_EQ(kong_unverified_level(k, id).codes, level->map.codes) << "id " << id;
      distinct.insert(level->map.codes);
      steps += level->solution_steps;
      longest = std::max<int64_t>(longest, level->solution_steps);
    }
    const double duplicates = 1.0 - static_cast<double>(distinct.size()) / static_cast<double>(n);
    std::printf(
        "[ levels ] %-6s %lld ids: all solvable, %lld unsolvable redrawn, duplicates %.4f, "
        "shortest solution mean %.1f max %lld agent steps\n",
        family.c_str(), static_cast<long long>(n), static_cast<long long>(redrawn), duplicates,
        steps / static_cast<double>(n), static_cast<long long>(longest));
    EXPECT_EQ(redrawn, 0) << "the construction should leave nothing for the search to reject";
    // The fire concept is one floor of fires, so its levels repeat more (docs/monster_kong.md).
    EXPECT_LT(duplicates, family == "fire" ? 0.15 : 0.05);
  }
}

// The proof's action sequence, played through MonsterKong-v0 on a one-level range, wins at its
// last step (the search and the batch env step the same physics).
TEST(MonsterKongLevels, SolutionsReplayThroughTheEnv) {
  for (const auto& family : kong_level_families())
    for (int64_t id = 0; id < 12; ++id) {
      SCOPED_TRACE(family + " " + std::to_string(id));
      const auto level = kong_level(kong_family_knobs(family), KongParams{}, id);
      const KongLayout layout = build_kong_layout(level->map, false);
      const KongSolution s = kong_solve(layout, KongParams{}, {kKongLevelProofSteps, 400000});
      ASSERT_TRUE(s.solved);
      auto env = make_kong(
          1, {{"levels", {{"family", family}, {"start", id}, {"count", 1}}}, {"obs", "grid"}});
      env->reset(uint64_t{0});
      EXPECT_EQ(env->info("level")[0], id);
      for (std::size_t t = 0; t < s.actions.size(); ++t) {
        env->step(std::vector<int32_t>{s.actions[t]});
        ASSERT_EQ(env->terminated()[0], t + 1 == s.actions.size() ? 1 : 0) << "step " << t;
      }
      EXPECT_EQ(env->info("cause")[0], kKongWin);
    }
}

// A level is a function of its id: fixed codes for a few ids of each family, so that a change of
// the generator (which would change every stored result on generated levels) fails here.
TEST(MonsterKongLevels, IdsGiveFixedLevels) {
  std::map<std::string, std::string> digest;
  for (const auto& family : kong_level_families()) {
    uint64_t h = 1469598103934665603ull;
    for (int64_t id : {0, 1, 2, 1000, 123456789})
      for (uint8_t c : kong_level(kong_family_knobs(family), KongParams{}, id)->map.codes)
        h = (h ^ c) * 1099511628211ull;
    char text[17];
    std::snprintf(text, sizeof(text), "%016llx", static_cast<unsigned long long>(h));
    digest[family] = text;
    std::printf("[ levels ] %s digest %s\n", family.c_str(), text);
  }
  EXPECT_EQ(digest["target"], "9e8d814da326a9a8");
  EXPECT_EQ(digest["ladder"], "02b033d220599d58");
  EXPECT_EQ(digest["fire"], "cb6ec75bd47eb818");
}

// Each shipped map's counts (floors, ladders, gaps, monsters; fire present or not) occur among
// its family's generated levels: target.csv in "target", ladder_*.csv in "ladder", fire_*.csv in
// "fire".
TEST(MonsterKongLevels, ShippedFeaturesOccur) {
  for (const auto& family : kong_level_families()) {
    // Fire levels prove in microseconds, and two holes in one floor are rare among them.
    const int64_t n = std::min<int64_t>(check_count(), 300) * (family == "fire" ? 10 : 1);
    std::set<int32_t> floors, ladders, gaps, monsters;
    std::set<bool> fire;
    for (int64_t id = 0; id < n; ++id) {
      const auto f = kong_map_features(kong_level(kong_family_knobs(family), {}, id)->map);
      floors.insert(f.floors);
      ladders.insert(f.ladders);
      gaps.insert(f.gaps);
      monsters.insert(f.monsters);
      fire.insert(f.pits > 0);
    }
    for (const auto& name : shipped_kong_maps()) {
      const std::string base = std::filesystem::path(name).stem().string();
      if (base.rfind(family, 0) != 0) continue;
      SCOPED_TRACE(name);
      const auto f = kong_map_features(load_kong_map(find_map_file(name)));
      EXPECT_TRUE(floors.count(f.floors)) << "floors " << f.floors;
      EXPECT_TRUE(ladders.count(f.ladders)) << "ladders " << f.ladders;
      EXPECT_TRUE(gaps.count(f.gaps)) << "gaps " << f.gaps;
      EXPECT_TRUE(monsters.count(f.monsters)) << "monsters " << f.monsters;
      EXPECT_TRUE(fire.count(f.pits > 0)) << "fire " << f.pits;
    }
  }
}

// Episodes draw their levels from the range by the env's own stream: any thread count gives the
// same levels and observations; the ids stay in the range and cover it.
TEST(MonsterKongLevels, RangesAreBitIdenticalAcrossThreads) {
  const json config = {
      {"levels", {{"start", 500}, {"count", 40}}}, {"obs", "symbolic"}, {"max_episode_frames", 80}};
  auto one = make_kong(64, config, {1, 0});
  auto two = make_kong(64, config, {2, 8});
  one->reset(uint64_t{7});
  two->reset(uint64_t{7});
  std::set<int32_t> seen;
  std::vector<int32_t> actions(64);
  for (int t = 0; t < 200; ++t) {
    for (int64_t i = 0; i < 64; ++i) actions[i] = static_cast<int32_t>((i * 7 + t * 3) % 6);
    one->step(actions);
    two->step(actions);
    const auto a = one->observation<uint8_t>(), b = two->observation<uint8_t>();
    ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << "step " << t;
    for (int64_t i = 0; i < 64; ++i) {
      const int32_t id = one->info("level")[i];
      ASSERT_EQ(id, two->info("level")[i]);
      ASSERT_GE(id, 500);
      ASSERT_LT(id, 540);
      seen.insert(id);
    }
  }
  EXPECT_GT(seen.size(), 35u);
}

// A level exported as a map file plays as the generated level does: the same observations for
// the same actions.
TEST(MonsterKongLevels, ExportedLevelsPlayIdentically) {
  const auto dir = std::filesystem::temp_directory_path() / "shoal_kong_export_test";
  std::filesystem::create_directories(dir);
  for (const auto& family : kong_level_families()) {
    const int64_t id = 77;
    const auto level = kong_level(kong_family_knobs(family), {}, id);
    const auto path = dir / (family + ".csv");
    std::ofstream(path) << format_kong_map(level->map, family + " level 77");
    for (const char* obs : {"symbolic", "pixels"}) {
      auto gen = make_kong(8, {{"levels", {{"family", family}, {"start", id}, {"count", 1}}},
                               {"obs", obs},
                               {"fm", true}});
      auto file = make_kong(8, {{"maps", {path.string()}}, {"obs", obs}, {"fm", true}});
      gen->reset(uint64_t{3});
      file->reset(uint64_t{3});
      std::vector<int32_t> actions(8);
      for (int t = 0; t < 150; ++t) {
        for (int64_t i = 0; i < 8; ++i) actions[i] = static_cast<int32_t>((i + t * 5) % 6);
        gen->step(actions);
        file->step(actions);
        const auto a = gen->observation<uint8_t>(), b = file->observation<uint8_t>();
        ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << family << " " << obs << " " << t;
      }
    }
  }
  std::filesystem::remove_all(dir);
}

// Bad ranges and knobs: a ConfigError naming the key and what is allowed, before anything runs.
TEST(MonsterKongLevels, BadRangesAreConfigErrors) {
  const auto expect_error = [](const json& levels, const std::string& words) {
    try {
      make_kong(4, {{"levels", levels}});
      ADD_FAILURE() << levels.dump() << " was accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expect_error({{"family", "maze"}}, "'levels.family' = \"maze\" must be one of");
  expect_error({{"family", "concepts"}, {"pits", 1}}, "is not a knob of family \"concepts\"");
  expect_error({{"start", -1}, {"count", 10}}, "'levels.start' = -1 must be an integer in [0,");
  expect_error({{"count", -5}}, "'levels.count' = -5 must be an integer in [0,");
  expect_error({{"start", 2147483000}, {"count", 1000}}, "passes the last level id 2147483647");
  expect_error({{"floors", 9}}, "'levels.floors' = [9, 9] leaves no room: 16 rows hold 1 to 4");
  expect_error({{"rows", 8}, {"floors", 3}}, "8 rows hold 1 to 2 floors");
  expect_error({{"floors", {3, 2}}}, "with lo <= hi");
  expect_error({{"pits", 30}}, "knobs leave no room");
  expect_error({{"ladders", 0}}, "'levels.ladders' = [0, 0] must start at 1");
  expect_error({{"size", 3}}, "unknown key 'size'");
  expect_error(json::array({1, 2}), "'levels' = [1,2] must be a");
  try {
    make_kong(4, {{"levels", {{"count", 5}}}, {"maps", {"monster_kong/target.csv"}}});
    ADD_FAILURE() << "levels and maps together were accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'levels' and 'maps' are both given"), std::string::npos);
  }
}

}  // namespace
}  // namespace shoal

namespace shoal {
namespace {

using namespace shoal::testing;
using nlohmann::json;

// The curriculum's mixture: even ids are ladder levels, odd ids fire levels, the same maps as
// those families give for the ids.
TEST(MonsterKongLevels, ConceptLevelsMixLadderAndFire) {
  const KongLevelKnobs concepts = kong_family_knobs("concepts");
  for (int64_t id = 0; id < 20; ++id) {
    const auto family = id % 2 == 0 ? "ladder" : "fire";
    EXPECT_EQ(kong_level(concepts, {}, id)->map.codes,
              kong_level(kong_family_knobs(family), {}, id)->map.codes)
        << id;
  }
}

// An unlimited range (count 0) draws each episode's level into the env's own layout: its ids
// spread over the whole range, it is bit-identical across thread counts and chunkings, and an
// env plays what a one-level range of the id it drew plays (same seed, same actions).
TEST(MonsterKongLevels, UnlimitedRangesPlayTheirLevels) {
  for (const char* obs : {"symbolic", "pixels"}) {
    SCOPED_TRACE(obs);
    const json config = {{"levels", {{"start", 100}, {"count", 0}}},
                         {"obs", obs},
                         {"fm", true},
                         {"rpp", true},
                         {"max_episode_frames", 120}};
    auto one = make_kong(48, config, {1, 0});
    auto two = make_kong(48, config, {2, 16});
    one->reset(uint64_t{5});
    two->reset(uint64_t{5});
    std::vector<int32_t> first(48);
    for (int64_t i = 0; i < 48; ++i) first[i] = one->info("level")[i];
    std::set<int32_t> ids(first.begin(), first.end());
    EXPECT_EQ(ids.size(), 48u);
    EXPECT_GT(*ids.rbegin(), 1 << 24);  // the range reaches far past its start

    // The first episode of each env against a one-level range of the id it drew.
    std::vector<std::unique_ptr<BatchEnv>> single;
    for (int64_t i = 0; i < 48; ++i) {
      json c = config;
      c["levels"] = {{"start", first[i]}, {"count", 1}};
      single.push_back(make_kong(1, c));
      single.back()->reset(uint64_t{5} + static_cast<uint64_t>(i));
    }
    std::vector<uint8_t> ended(48, 0);
    std::vector<int32_t> actions(48);
    const std::size_t row = one->observation_bytes().size() / 48;
    for (int t = 0; t < 60; ++t) {
      for (int64_t i = 0; i < 48; ++i) actions[i] = static_cast<int32_t>((i * 5 + t) % 6);
      one->step(actions);
      two->step(actions);
      const auto a = one->observation_bytes(), b = two->observation_bytes();
      ASSERT_TRUE(std::equal(a.begin(), a.end(), b.begin())) << "step " << t;
      for (int64_t i = 0; i < 48; ++i) {
        if (ended[i]) continue;
        single[i]->step(std::vector<int32_t>{actions[i]});
        const auto s = single[i]->observation_bytes();
        ASSERT_TRUE(std::equal(s.begin(), s.end(), a.begin() + i * row))
            << "env " << i << " step " << t;
        ended[i] = one->terminated()[i] || one->truncated()[i];
      }
    }
    for (int64_t i = 0; i < 48; ++i) EXPECT_EQ(one->info("level")[i], two->info("level")[i]);
  }
}

}  // namespace
}  // namespace shoal
