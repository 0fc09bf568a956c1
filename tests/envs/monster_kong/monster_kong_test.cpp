// The SoA Monster Kong kernel against the scalar reference, and its determinism.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/rng.h"
#include "envs/monster_kong/kong_env_util.h"
#include "envs/monster_kong/monster_kong_reference.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

int32_t random_action(int64_t env, int t) {
  CounterRng rng(static_cast<uint64_t>(env), 0, static_cast<uint32_t>(t), RngStream::Policy);
  return static_cast<int32_t>(rng.uniform_int(kKongNumActions));
}

// Random actions biased toward right/jump/up so that episodes reach ladders, fire and monsters.
int32_t exploring_action(int64_t env, int t) {
  CounterRng rng(static_cast<uint64_t>(env), 1, static_cast<uint32_t>(t), RngStream::Policy);
  const uint32_t u = rng.uniform_int(10);
  constexpr int32_t kChoice[10] = {kKongRight, kKongRight, kKongRight, kKongJump, kKongUp,
                                   kKongUp,    kKongLeft,  kKongDown,  kKongStay, kKongJump};
  return kChoice[u];
}

struct EndCounts {
  int64_t wins = 0, deaths = 0, truncations = 0;
};

// Steps a batch and one reference per env with the same actions and compares every state
// column and output of every env at every step; counts how the episodes ended.
void expect_matches_reference(const nlohmann::json& config, int64_t n, int steps,
                              int32_t (*policy)(int64_t, int), EndCounts& ends) {
  auto env = make_kong(n, config, {2, 0, false});
  const auto& spec = env->spec();
  KongRefConfig rc;
  for (const auto& name : spec.config["maps"])
    rc.maps.push_back(load_kong_map(find_map_file(name.get<std::string>())));
  for (const auto& w : spec.config["map_weights"]) rc.weights.push_back(w.get<double>());
  rc.params = kong_params_from_config(spec.config);
  rc.rpp = spec.config["rpp"];
  rc.spr = spec.config["spr"];
  rc.fm = spec.config["fm"];
  rc.max_episode_steps = spec.max_episode_steps;
  std::vector<KongReference> refs(n, KongReference(rc));

  constexpr uint64_t kSeed = 123;
  env->reset(kSeed);
  for (int64_t i = 0; i < n; ++i) refs[i].reset(kSeed + i);
  std::vector<int32_t> actions(n);
  for (int t = 1; t <= steps; ++t) {
    for (int64_t i = 0; i < n; ++i) actions[i] = policy(i, t);
    env->step(actions);
    const auto& s = kong_state(*env);
    for (int64_t i = 0; i < n; ++i) {
      const KongRefOutput r = refs[i].step(actions[i]);
      const std::string where = "step " + std::to_string(t) + " env " + std::to_string(i);
      ASSERT_EQ(s.x[i], r.x) << where;
      ASSERT_EQ(s.y[i], r.y) << where;
      ASSERT_EQ(s.speed[i], r.speed) << where;
      ASSERT_EQ(s.jumping[i] != 0, r.jumping) << where;
      ASSERT_EQ(s.on_ladder[i] != 0, r.on_ladder) << where;
      ASSERT_EQ(s.alive[i], r.alive) << where;
      ASSERT_EQ(env->reward()[i], r.reward) << where;
      ASSERT_EQ(env->terminated()[i] != 0, r.terminated) << where;
      ASSERT_EQ(env->truncated()[i] != 0, r.truncated) << where;
      ASSERT_EQ(env->info("map")[i], r.map) << where;
      if (r.terminated) {
        ASSERT_EQ(env->info("cause")[i], r.cause) << where;
        ends.wins += r.cause == kKongWin;
        ends.deaths += r.cause != kKongWin;
      }
      ends.truncations += r.truncated;
    }
  }
}

TEST(MonsterKong, KernelMatchesReferenceOnEveryShippedMap) {
  // Each map alone (so every map is covered), repeat 1 and 4, uniform random actions.
  for (const auto& name : shipped_kong_maps()) {
    SCOPED_TRACE(name);
    for (int repeat : {1, 4}) {
      EndCounts ends;
      expect_matches_reference(
          {{"maps", {name}}, {"obs", "grid"}, {"action_repeat", repeat}, {"max_episode_steps", 60}},
          16, 150, random_action, ends);
      EXPECT_GT(ends.truncations + ends.wins + ends.deaths, 16);  // autoresets were exercised
    }
  }
}

TEST(MonsterKong, KernelMatchesReferenceWithRandomizationAndWeights) {
  auto maps = nlohmann::json(shipped_kong_maps());
  nlohmann::json weights = nlohmann::json::array();
  for (std::size_t k = 0; k < maps.size(); ++k) weights.push_back(1.0 + static_cast<double>(k));
  EndCounts ends;
  expect_matches_reference({{"maps", maps},
                            {"map_weights", weights},
                            {"obs", "grid"},
                            {"rpp", true},
                            {"spr", true},
                            {"fm", true},
                            {"max_episode_steps", 80}},
                           96, 400, exploring_action, ends);
  // The streams reach both ends of an episode, so those paths are compared too.
  EXPECT_GT(ends.wins, 0);
  EXPECT_GT(ends.deaths, 0);
  std::printf("[ compared ] %lld wins, %lld deaths, %lld time limits\n",
              static_cast<long long>(ends.wins), static_cast<long long>(ends.deaths),
              static_cast<long long>(ends.truncations));
}

TEST(MonsterKong, FrameLimitMatchesReference) {
  // Long episodes on a map where random play rarely ends them: with action repeat 4 and no step
  // limit in the way, the reference preset's 2,001-frame limit ends them inside agent step 501.
  EndCounts ends;
  expect_matches_reference({{"maps", {"monster_kong/ladder_1b.csv"}},
                            {"obs", "grid"},
                            {"action_repeat", 4},
                            {"max_episode_steps", 100000}},
                           8, 1100, random_action, ends);
  EXPECT_GT(ends.truncations, 0);
}

TEST(MonsterKong, PlePresetMatchesReference) {
  EndCounts ends;
  expect_matches_reference({{"preset", "ple"},
                            {"maps", {"monster_kong/ladder_2a.csv"}},
                            {"obs", "grid"},
                            {"max_episode_steps", 100}},
                           32, 300, exploring_action, ends);
  EXPECT_GT(ends.truncations + ends.wins + ends.deaths, 32);
}

TEST(MonsterKong, OtherBoxSizesMatchReference) {
  // A box larger than a cell takes the kernel's general cell loops, a smaller one the 2 x 2
  // fast path with corners that coincide more often; both against the reference.
  // An open map with room around the start for the larger box.
  const std::string map = write_temp_file(
      "open.csv",
      "9,9,9,9,9,9,9,9,9,9,9,9,9,9,9,9\n9,0,0,0,0,0,0,0,0,0,0,0,0,0,0,9\n9,0,0,0,0,0,0,0,0,0,0,20,"
      "0,0,0,9\n9,0,0,0,0,0,1,1,1,1,2,2,1,1,1,1\n9,0,0,0,0,0,0,0,0,0,2,2,0,0,0,9\n9,0,0,0,11,0,0,0,"
      "0,0,2,2,0,0,0,9\n9,1,1,1,1,1,1,1,1,1,1,2,2,0,0,9\n9,0,0,0,0,0,0,0,0,0,0,2,2,0,0,9\n9,0,0,0,"
      "0,12,0,0,0,0,0,2,2,0,0,9\n9,1,1,1,1,1,1,1,0,1,1,1,2,2,1,9\n9,0,0,0,0,0,0,0,0,0,0,0,0,2,2,"
      "9\n9,0,0,0,0,0,11,0,0,0,0,0,0,2,2,9\n9,1,1,1,0,0,1,1,1,1,1,1,1,1,1,9\n9,0,0,0,0,0,0,0,0,0,0,"
      "0,0,0,0,9\n9,0,0,21,0,0,0,0,0,12,0,0,0,0,0,9\n9,9,9,9,9,9,9,9,9,9,9,9,9,9,9,9\n");
  for (const auto& [w, h] : {std::pair{17, 16}, std::pair{10, 12}}) {
    SCOPED_TRACE(std::to_string(w) + "x" + std::to_string(h));
    EndCounts ends;
    expect_matches_reference({{"maps", {map}},
                              {"obs", "grid"},
                              {"player_width", w},
                              {"player_height", h},
                              {"fm", true},
                              {"max_episode_steps", 60}},
                             32, 200, exploring_action, ends);
    EXPECT_GT(ends.truncations + ends.wins + ends.deaths, 32);
  }
}

// Every output byte of a run, for the thread comparison.
std::vector<uint8_t> run_bytes(const nlohmann::json& config, ParallelConfig parallel, int64_t n,
                               int steps) {
  auto env = make_kong(n, config, parallel);
  env->reset(uint64_t{9});
  std::vector<uint8_t> out;
  std::vector<int32_t> actions(n);
  const auto add = [&](auto span) {
    const auto* p = reinterpret_cast<const uint8_t*>(span.data());
    out.insert(out.end(), p, p + span.size_bytes());
  };
  for (int t = 1; t <= steps; ++t) {
    for (int64_t i = 0; i < n; ++i) actions[i] = exploring_action(i, t);
    env->step(actions);
    add(env->observation_bytes());
    add(env->reward());
    add(env->terminated());
    add(env->truncated());
    add(env->info("map"));
    add(env->info("cause"));
  }
  return out;
}

TEST(MonsterKong, OneAndTwoThreadsAndAnyChunkGiveIdenticalResults) {
  for (const char* obs : {"grid", "pixels"}) {
    const nlohmann::json config = {
        {"maps", shipped_kong_maps()}, {"obs", obs}, {"rpp", true}, {"spr", true}, {"fm", true},
        {"max_episode_steps", 50}};
    const auto base = run_bytes(config, {1, 0, false}, 256, 60);
    EXPECT_TRUE(run_bytes(config, {2, 0, false}, 256, 60) == base) << obs;
    EXPECT_TRUE(run_bytes(config, {2, 37, false}, 256, 60) == base) << obs;
  }
}

TEST(MonsterKong, MapDrawFollowsTheWeights) {
  // Weights 1 : 0 : 3 over many episodes' first draws: map 1 never, map 2 about 3/4.
  auto env = make_kong(
      4000, {{"maps",
              {"monster_kong/fire_1a.csv", "monster_kong/fire_1b.csv", "monster_kong/target.csv"}},
             {"map_weights", {1.0, 0.0, 3.0}},
             {"obs", "grid"}});
  env->reset(uint64_t{5});
  int64_t count[3] = {0, 0, 0};
  for (int32_t m : env->info("map")) ++count[m];
  EXPECT_EQ(count[1], 0);
  EXPECT_NEAR(static_cast<double>(count[2]) / 4000.0, 0.75, 0.03);
  EXPECT_EQ(count[0] + count[2], 4000);
}

TEST(MonsterKong, GridObservationShowsLiveCellsAndPlayerCell) {
  auto env = make_kong(1, {{"maps", {"monster_kong/target.csv"}}, {"obs", "grid"}});
  env->reset(uint64_t{0});
  const auto obs = env->observation<uint8_t>();
  ASSERT_EQ(obs.size(), 16u * 16u + 2u);
  const KongMap map = load_kong_map(find_map_file("monster_kong/target.csv"));
  for (int32_t c = 0; c < 256; ++c) {
    const uint8_t code = map.codes[c];
    EXPECT_EQ(obs[c], code == kKongPlayer ? 0 : code) << c;
  }
  EXPECT_EQ(obs[256], 14);  // the start: row 14, column 1
  EXPECT_EQ(obs[257], 1);
  env->step(std::vector<int32_t>{kKongRight});  // 4 frames x 7 px: x 22.5 -> 50.5, column 3
  EXPECT_EQ(env->observation<uint8_t>()[257], 3);
}

}  // namespace
}  // namespace shoal
