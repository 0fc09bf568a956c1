// Monster Kong config errors: every bad value is a ConfigError (or FileError for a bad map file)
// whose message names the key, the value and what was expected.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "envs/monster_kong/kong_env_util.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;
using ::testing::AllOf;
using ::testing::HasSubstr;

std::string config_error(const nlohmann::json& config) {
  return error_message<ConfigError>([&] { make_kong(2, config); });
}

TEST(MonsterKongConfig, BadObservationModeNamesTheChoices) {
  EXPECT_THAT(config_error({{"obs", "rgbd"}}),
              AllOf(HasSubstr("MonsterKong-v0"), HasSubstr("'obs'"), HasSubstr("\"rgbd\""),
                    HasSubstr("\"pixels\", \"grid\", \"symbolic\", \"rgb\"")));
  EXPECT_THAT(config_error({{"obs", 3}}), AllOf(HasSubstr("'obs'"), HasSubstr("= 3")));
}

TEST(MonsterKongConfig, BadPresetAndUnknownKey) {
  EXPECT_THAT(config_error({{"preset", "atari"}}),
              AllOf(HasSubstr("'preset'"), HasSubstr("\"atari\""), HasSubstr("\"reference\""),
                    HasSubstr("\"ple\"")));
  EXPECT_THAT(config_error({{"preset", 1}}), HasSubstr("'preset' = 1"));
  EXPECT_THAT(config_error({{"lives", 3}}),
              AllOf(HasSubstr("unknown config key 'lives'"), HasSubstr("action_repeat")));
}

TEST(MonsterKongConfig, OutOfRangeIntegersNameTheRange) {
  EXPECT_THAT(config_error({{"action_repeat", 0}}),
              AllOf(HasSubstr("'action_repeat' = 0"), HasSubstr("[1, 64]")));
  EXPECT_THAT(config_error({{"action_repeat", 65}}),
              AllOf(HasSubstr("'action_repeat' = 65"), HasSubstr("[1, 64]")));
  EXPECT_THAT(config_error({{"action_repeat", 2.5}}), HasSubstr("'action_repeat' = 2.5"));
  EXPECT_THAT(config_error({{"frame_stack", 0}}),
              AllOf(HasSubstr("'frame_stack' = 0"), HasSubstr("[1, 16]")));
  EXPECT_THAT(config_error({{"obs_size", 4}}),
              AllOf(HasSubstr("'obs_size' = 4"), HasSubstr("[8, 256]")));
  EXPECT_THAT(config_error({{"max_episode_steps", 0}}), HasSubstr("'max_episode_steps' = 0"));
  EXPECT_THAT(config_error({{"probe_px", 16}}),
              AllOf(HasSubstr("'probe_px' = 16"), HasSubstr("[1, 15]")));
  EXPECT_THAT(config_error({{"player_width", 61}}),
              AllOf(HasSubstr("'player_width' = 61"), HasSubstr("[1, 60]")));
}

TEST(MonsterKongConfig, NonPositivePhysicsConstants) {
  for (const char* key :
       {"move_speed", "jump_speed", "gravity", "max_fall_speed", "climb_speed", "land_offset"}) {
    SCOPED_TRACE(key);
    EXPECT_THAT(config_error({{key, 0.0}}),
                AllOf(HasSubstr(std::string("'") + key + "'"), HasSubstr("positive")));
    EXPECT_THAT(config_error({{key, -1.5}}), HasSubstr("-1.5"));
  }
  EXPECT_THAT(config_error({{"gravity", "high"}}), HasSubstr("'gravity' = \"high\""));
}

TEST(MonsterKongConfig, BadMapLists) {
  EXPECT_THAT(config_error({{"maps", nlohmann::json::array()}}),
              AllOf(HasSubstr("'maps'"), HasSubstr("empty")));
  EXPECT_THAT(config_error({{"maps", {7}}}),
              AllOf(HasSubstr("'maps'"), HasSubstr("7"), HasSubstr("map file names")));
  EXPECT_THAT(config_error({{"maps", "monster_kong/target.csv"}}), HasSubstr("'maps'"));
  // Maps of two sizes in one set.
  const std::string small = write_temp_file("small.csv",
                                            "9,9,9,9\n"
                                            "9,21,20,9\n"
                                            "9,9,9,9\n");
  EXPECT_THAT(
      config_error({{"maps", {"monster_kong/target.csv", small}}}),
      AllOf(HasSubstr("small.csv"), HasSubstr("3x4"), HasSubstr("16x16"), HasSubstr("one size")));
  // A file that does not exist is a FileError naming it.
  EXPECT_THAT(error_message<FileError>([] {
                make_kong(1, {{"maps", {"monster_kong/no_such_map.csv"}}});
              }),
              HasSubstr("no_such_map.csv"));
}

TEST(MonsterKongConfig, BadMapWeights) {
  const nlohmann::json two = {"monster_kong/fire_1a.csv", "monster_kong/target.csv"};
  EXPECT_THAT(config_error({{"maps", two}, {"map_weights", {1.0}}}),
              AllOf(HasSubstr("'map_weights' has 1 entries for 2 maps")));
  EXPECT_THAT(
      config_error({{"maps", two}, {"map_weights", {1.0, -2.0}}}),
      AllOf(HasSubstr("'map_weights' entry 1"), HasSubstr("-2.0"), HasSubstr("non-negative")));
  EXPECT_THAT(config_error({{"maps", two}, {"map_weights", {1.0, "x"}}}),
              AllOf(HasSubstr("entry 1"), HasSubstr("\"x\"")));
  EXPECT_THAT(config_error({{"maps", two}, {"map_weights", {0.0, 0.0}}}), HasSubstr("sums to 0"));
  // Weights whose sum overflows to infinity cannot be normalised.
  EXPECT_THAT(config_error({{"maps",
                             {"monster_kong/fire_1a.csv", "monster_kong/fire_1b.csv",
                              "monster_kong/target.csv"}},
                            {"map_weights", {1e308, 1e308, 1e308}}}),
              AllOf(HasSubstr("'map_weights'"), HasSubstr("finite")));
}

TEST(MonsterKongConfig, GoodConfigStillBuilds) {
  // The checks above reject only bad values: the edges of every range are accepted.
  auto env = make_kong(2, {{"action_repeat", 64},
                           {"frame_stack", 1},
                           {"obs_size", 8},
                           {"probe_px", 15},
                           {"map_weights", {2.0}}});
  EXPECT_THAT(env->spec().observation.shape, ::testing::ElementsAre(1, 8, 8));
}

}  // namespace
}  // namespace shoal
