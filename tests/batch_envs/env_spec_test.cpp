// What an env's spec tells a client without looking inside the env: action names, the grid's
// shape, the cell probe of grid envs, and action scripts by name.
#include <gtest/gtest.h>

#include <set>

#include "batch_envs/action_script.h"
#include "core/error.h"
#include "envs/mnist_game/mnist_env_util.h"
#include "envs/monster_kong/kong_env_util.h"
#include "test_util.h"

namespace shoal {
namespace {

using namespace shoal::testing;

std::unique_ptr<BatchEnv> make(const std::string& id, nlohmann::json config = {}) {
  MakeOptions options;
  options.config = config.is_null() ? nlohmann::json::object() : std::move(config);
  return make_env(id, options);
}

TEST(EnvSpec, EveryEnvNamesItsActions) {
  const std::string mnist = write_fixture_dir();
  for (auto [id, config] : std::vector<std::pair<std::string, nlohmann::json>>{
           {"CartPole-v1", {}},
           {"FishMaze-v0", {}},
           {"MonsterKong-v0", {}},
           {"MnistGame-v0", {{"data_dir", mnist}, {"ops", "+0,+1,*2,*3"}}}}) {
    const auto env = make(id, config);
    const EnvSpec& spec = env->spec();
    ASSERT_EQ(static_cast<int32_t>(spec.action_names.size()), spec.num_actions) << id;
    EXPECT_EQ(std::set<std::string>(spec.action_names.begin(), spec.action_names.end()).size(),
              spec.action_names.size())
        << id << ": names repeat";
    for (const auto& n : spec.action_names) EXPECT_FALSE(n.empty()) << id;
  }
  EXPECT_EQ(make("MonsterKong-v0")->spec().action_names,
            (std::vector<std::string>{"left", "right", "jump", "up", "down", "stay"}));
  EXPECT_EQ(make("FishMaze-v0")->spec().action_names,
            (std::vector<std::string>{"north", "east", "south", "west"}));
  EXPECT_EQ(make("MnistGame-v0", {{"data_dir", mnist}, {"ops", "-1,*3"}})->spec().action_names,
            (std::vector<std::string>{"-1", "*3"}));
}

TEST(EnvSpec, GridEnvsGiveTheirGridShape) {
  const auto fish = make("FishMaze-v0");
  EXPECT_EQ(fish->spec().grid_rows, 10);
  EXPECT_EQ(fish->spec().grid_cols, 10);
  const auto kong = make("MonsterKong-v0", {{"obs", "grid"}});
  const EnvSpec& k = kong->spec();
  EXPECT_GT(k.grid_rows, 0);
  EXPECT_EQ(k.observation.shape, (std::vector<int64_t>{k.grid_rows * k.grid_cols + 2}));
  EXPECT_EQ(make("CartPole-v1")->spec().grid_rows, 0);
}

TEST(EnvSpec, KongCellProbePlacesThePlayerInEveryFreeCell) {
  auto env =
      make("MonsterKong-v0",
           {{"obs", "grid"}, {"maps", {std::string(SHOAL_TEST_DATA_DIR) + "/kong_tiny.csv"}}});
  EXPECT_NE(
      error_message<InvalidArgument>([&] { env->probe_cells(0); }).find("before the first reset"),
      std::string::npos);
  env->reset(uint64_t{0});
  const CellProbe p = env->probe_cells(0);
  const EnvSpec& spec = env->spec();
  const auto cells = static_cast<std::size_t>(spec.grid_rows * spec.grid_cols);
  const std::size_t row = spec.observation.row_bytes();
  ASSERT_EQ(p.standable.size(), cells);
  ASSERT_EQ(p.observations.size(), cells * row);
  ASSERT_EQ(p.tile_rgb.size(), cells * 3);
  int64_t free = 0;
  for (std::size_t c = 0; c < cells; ++c) {
    const auto* obs = reinterpret_cast<const uint8_t*>(p.observations.data() + c * row);
    if (!p.standable[c]) continue;
    ++free;
    // The grid row ends with the player's cell.
    EXPECT_EQ(obs[cells] * spec.grid_cols + obs[cells + 1], static_cast<int64_t>(c));
  }
  EXPECT_EQ(free, 14 * 13 - 1);  // 13 open rows of 14 cells, less the princess
  EXPECT_NE(error_message<InvalidArgument>([&] {
              env->probe_cells(1);
            }).find("expected an env in [0, 1)"),
            std::string::npos);
  auto cart = make("CartPole-v1");
  cart->reset(uint64_t{0});
  EXPECT_NE(error_message<InvalidArgument>([&] { cart->probe_cells(0); }).find("no cell probe"),
            std::string::npos);
}

TEST(EnvSpec, ActionScriptsUseTheSpecsNames) {
  const auto kong = make("MonsterKong-v0");
  const EnvSpec& spec = kong->spec();
  EXPECT_EQ(parse_action_script(spec, "right*2, jump,stay"), (std::vector<int32_t>{1, 1, 2, 5}));
  const auto unknown =
      error_message<InvalidArgument>([&] { parse_action_script(spec, "right,fly"); });
  EXPECT_NE(
      unknown.find("'fly': unknown action; MonsterKong-v0's actions are left, right, jump, up, "
                   "down, stay"),
      std::string::npos)
      << unknown;
  const auto count = error_message<InvalidArgument>([&] { parse_action_script(spec, "left*0"); });
  EXPECT_NE(count.find("'left*0': the repeat count must be an integer in [1, 1000000]"),
            std::string::npos)
      << count;
  const auto fish = make("FishMaze-v0");
  EXPECT_EQ(parse_action_script(fish->spec(), "west,north*2"), (std::vector<int32_t>{3, 0, 0}));
}

}  // namespace
}  // namespace shoal
