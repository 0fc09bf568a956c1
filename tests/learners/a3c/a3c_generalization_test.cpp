// The generalization pieces of the A3C learner: the egocentric view (the map re-centred on the
// player, so that the same surroundings give the same features anywhere on any level), its
// config errors, and the a3c_generalize sweep kind end to end on a tiny budget (records, per-level
// CSVs, the test curve, an expert started from, bad parameters named before anything runs).
#include <gtest/gtest.h>

#include <filesystem>
#include <set>

#include "core/error.h"
#include "learners/a3c/evaluate.h"
#include "learners/a3c/generalization.h"
#include "learners/a3c/model.h"
#include "learners/a3c/networks.h"
#include "sweep/a3c_generalize_runner.h"
#include "sweep/grid.h"
#include "sweep/sweep.h"
#include "sweep/sweep_test_util.h"

namespace shoal::a3c {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// A symbolic row of a rows x cols map with the player in (pr, pc), a ladder right of it, a wall
// under it and the princess in the top-left corner.
std::vector<std::uint8_t> ego_row(int rows, int cols, int pr, int pc) {
  std::vector<std::uint8_t> row(static_cast<std::size_t>(rows * cols + 7), 0);
  row[pr * cols + pc + 1] = 2;    // ladder
  row[(pr + 1) * cols + pc] = 1;  // wall
  row[0] = 20;                    // princess
  row[rows * cols] = static_cast<std::uint8_t>(pr);
  row[rows * cols + 1] = static_cast<std::uint8_t>(pc);
  row[rows * cols + 2] = 3;
  row[rows * cols + 4] = 128;
  return row;
}

TEST(A3cEgocentric, SameSurroundingsGiveTheSameFeatures) {
  const int rows = 12, cols = 10;
  const std::int64_t n = egocentric_feature_size(rows, cols);
  const std::int64_t wr = 2 * kKongEgoHalfRows + 1, wc = 2 * cols - 1, plane = wr * wc;
  ASSERT_EQ(n, 5 * plane + 7);
  std::vector<float> a(n), b(n);
  egocentric_features(ego_row(rows, cols, 5, 3).data(), rows, cols, a.data());
  egocentric_features(ego_row(rows, cols, 7, 6).data(), rows, cols, b.data());
  // The centre is the player's cell: a ladder one to the right, a wall one below, both places.
  const std::int64_t centre = kKongEgoHalfRows * wc + (cols - 1);
  for (const auto* f : {&a, &b}) {
    EXPECT_EQ((*f)[plane + centre + 1], 1.0f);  // ladder plane
    EXPECT_EQ((*f)[centre + wc], 1.0f);         // wall plane
    EXPECT_EQ((*f)[centre], 0.0f);
  }
  // Off the map reads as wall: the window's corner is outside for a player near the middle.
  EXPECT_EQ(a[0], 1.0f);
  // The princess's offset from the player, in map heights and widths.
  EXPECT_FLOAT_EQ(a[5 * plane + 5], -5.0f / rows);
  EXPECT_FLOAT_EQ(a[5 * plane + 6], -3.0f / cols);
  EXPECT_FLOAT_EQ(b[5 * plane + 5], -7.0f / rows);
  EXPECT_FLOAT_EQ(a[5 * plane], 3.0f / 30);  // x offset, as symbolic_features
}

TEST(A3cEgocentric, PresetAndConfigErrors) {
  const A3cConfig c = parse_a3c_config(a3c_preset("egocentric,sync", {}));
  EXPECT_TRUE(c.egocentric);
  EXPECT_EQ(make_model(c)->input_size(), egocentric_feature_size(16, 16));
  try {
    parse_a3c_config(a3c_preset("symbolic", {{"view", "top"}}));
    ADD_FAILURE() << "view 'top' accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("'view' = \"top\" must be \"map\""), std::string::npos)
        << e.what();
  }
  try {
    make_model(parse_a3c_config(a3c_preset("mlp", {{"view", "egocentric"}})));
    ADD_FAILURE() << "egocentric view on the grid observation accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("needs the symbolic observation"), std::string::npos);
  }
}

json tiny_sweep(const fs::path& out, json fixed) {
  json base = {
      {"preset", "egocentric,sync"},
      {"config", {{"hidden", 16}, {"mlp_hidden", 16}, {"icm_hidden", 16}, {"log_interval_s", 1e6}}},
      {"train_start", 100},
      {"train_count", 4},
      {"test_start", 0},
      {"test_count", 8},
      {"steps", 3000},
      {"eval_episodes", 6},
      {"probe_episodes", 4},
      {"probe_every", 1000},
      {"curve_points", 3}};
  base.merge_patch(fixed);
  return {{"name", "tiny"},
          {"runner", "a3c_generalize"},
          {"fixed", base},
          {"seeds", {{"count", 1}, {"start", 1}}},
          {"out", out.string()}};
}

sweep::SweepReport run(const json& c) {
  sweep::SweepOptions o;
  o.progress = false;
  return sweep::run_sweep(sweep::parse_sweep_config(c, "test"), o);
}

TEST(A3cGeneralize, TinySweepWritesRecordsCurvesAndPerLevelCsvs) {
  const auto dir = sweep::testing::scratch_dir();
  const auto pre = run(tiny_sweep(
      dir / "pre", {{"family", "concepts"}, {"train_count", 0}, {"keep_checkpoint", true}}));
  ASSERT_EQ(pre.failed, 0);
  const auto records = fs::directory_iterator(dir / "pre" / "runs");
  const fs::path record = records->path();
  const json r = sweep::read_json_file(record.string());
  const json& m = r.at("metrics");
  for (const char* set : {"train", "test", "target", "shipped", "map:ladder_1a"})
    for (const char* rep : {"r4", "r1"}) {
      const double v = m.at("success").at(set).at(rep).get<double>();
      EXPECT_GE(v, 0.0) << set;
      EXPECT_LE(v, 1.0) << set;
    }
  EXPECT_EQ(m.at("train_levels").at("count"), 0);
  EXPECT_EQ(m.at("test_curve").at("steps").front(), 0);
  EXPECT_GE(m.at("test_curve").at("steps").size(), 3u);
  sweep::testing::expect_deterministic_run(r);
  const std::string csv =
      sweep::testing::read_file(dir / "pre" / m.at("per_level").get<std::string>());
  EXPECT_EQ(csv.rfind("set,repeat,level,episodes,successes\ntrain,4,", 0), 0u) << csv;
  EXPECT_NE(csv.find("\ntest,1,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nmap:fire_3,4,0,6,"), std::string::npos) << csv;
  EXPECT_TRUE(fs::exists(dir / "pre" / m.at("kept_checkpoint").get<std::string>()));

  // A fine-tuning from that run's parameters, stopping at a test success of 1% (reached at
  // once or censored at the cap); the expert is named by its sweep's folder and parameters.
  json pre_params =
      tiny_sweep(dir / "pre",
                 {{"family", "concepts"}, {"train_count", 0}, {"keep_checkpoint", true}})["fixed"];
  const auto fine = run(tiny_sweep(
      dir / "fine",
      {{"expert",
        {{"store", (dir / "pre").string()}, {"params", pre_params}, {"arm", "concepts expert"}}},
       {"stop_at_test", 0.01}}));
  ASSERT_EQ(fine.failed, 0);
  const json f =
      sweep::read_json_file(fs::directory_iterator(dir / "fine" / "runs")->path().string());
  EXPECT_EQ(f.at("metrics").at("arm"), "concepts expert");
  EXPECT_EQ(f.at("metrics").at("expert"), record.stem().string());
  // One worker from the expert's committed copy (experts/): as deterministic as the build.
  // From a copy only this machine has (artifacts/), it cannot be redone elsewhere.
  sweep::testing::expect_deterministic_run(f);
  {
    const fs::path kept = dir / "pre" / m.at("kept_checkpoint").get<std::string>();
    const fs::path moved = dir / "kept.ckpt";
    fs::rename(kept, moved);
    const auto local = run(tiny_sweep(
        dir / "fine_local",
        {{"expert",
          {{"store", (dir / "pre").string()}, {"params", pre_params}, {"arm", "concepts expert"}}},
         {"stop_at_test", 0.01}}));
    fs::rename(moved, kept);
    ASSERT_EQ(local.failed, 0);
    const json g =
        sweep::read_json_file(fs::directory_iterator(dir / "fine_local" / "runs")->path().string());
    EXPECT_FALSE(g.at("deterministic").get<bool>());
  }
  const json& t = f.at("metrics").at("test_steps_to_threshold");
  EXPECT_TRUE(t.is_number_integer() || f.at("metrics").at("censored_at") == 3000) << f.dump();

  // The report of runs with a test threshold has Table 2's columns, one row per arm; a store
  // of fixed-budget runs has none.
  EXPECT_FALSE(fs::exists(dir / "pre" / "steps_to_test_threshold.csv"));
  const std::string table = sweep::testing::read_file(dir / "fine" / "steps_to_test_threshold.csv");
  EXPECT_EQ(table.rfind("setup,arm,n,converged,censored,", 0), 0u) << table;
  EXPECT_NE(table.find("\negocentric,sync,concepts expert,1,"), std::string::npos) << table;
  const json report =
      sweep::read_json_file((dir / "fine" / "steps_to_test_threshold.json").string());
  EXPECT_EQ(report.at("setups").at("egocentric,sync").at("concepts expert").at("n"), 1);
}

// With a validation range the record also scores the parameters that the validation probes
// picked, and keeps them beside the final ones.
TEST(A3cGeneralize, ValidationRangeSelectsParameters) {
  const auto dir = sweep::testing::scratch_dir();
  const auto rep =
      run(tiny_sweep(dir, {{"select_start", 50}, {"select_count", 8}, {"keep_checkpoint", true}}));
  ASSERT_EQ(rep.failed, 0);
  const json r = sweep::read_json_file(fs::directory_iterator(dir / "runs")->path().string());
  const json& m = r.at("metrics");
  const json& sel = m.at("selected");
  const auto& steps = m.at("test_curve").at("steps");
  EXPECT_EQ(m.at("validation_curve").at("steps"), steps);
  const auto& values = m.at("validation_curve").at("success");
  ASSERT_EQ(values.size(), steps.size());
  // The earliest probe with the highest validation score.
  std::size_t best = 0;
  for (std::size_t k = 1; k < values.size(); ++k)
    if (values[k].get<double>() > values[best].get<double>()) best = k;
  EXPECT_EQ(sel.at("steps"), steps[best]);
  EXPECT_EQ(sel.at("validation"), values[best]);
  for (const char* set : {"train", "test", "target", "shipped"})
    EXPECT_LE(sel.at("success").at(set).at("r1").get<double>(), 1.0) << set;
  EXPECT_EQ(m.at("validation_levels").at("start"), 50);
  EXPECT_TRUE(fs::exists(dir / sel.at("kept_checkpoint").get<std::string>()));
  EXPECT_TRUE(fs::exists(dir / sel.at("per_level").get<std::string>()));
  if (sel.at("steps") == m.at("steps")) {
    EXPECT_EQ(sel.at("params_hash"), m.at("params_hash"));
  }
  // The final checkpoint kept through the evaluation is gone once the record is made.
  for (const auto& e : fs::recursive_directory_iterator(dir / "artifacts"))
    EXPECT_EQ(e.path().filename().string().find("resume.ckpt"), std::string::npos) << e.path();
  sweep::testing::expect_deterministic_run(r);
}

// The committed curriculum fine-tuning names runs its pre-training config makes, seed by seed,
// and every committed generalization config passes the kind's checks.
TEST(A3cGeneralize, CommittedConfigsAreConsistent) {
  const std::string dir = std::string(SHOAL_TEST_DATA_DIR) + "/../../sweeps/";
  const auto pre = sweep::parse_sweep_config(
      sweep::read_json_file(dir + "kong_curriculum_pretrain.json"), "pre");
  const auto fine = sweep::parse_sweep_config(
      sweep::read_json_file(dir + "kong_curriculum_finetune.json"), "fine");
  std::set<std::string> ids;
  for (const auto& r : sweep::expand(pre)) ids.insert(r.id);
  int experts = 0;
  for (const auto& r : sweep::expand(fine)) {
    const json& e = r.params.at("expert");
    if (e.empty()) continue;
    ++experts;
    EXPECT_TRUE(ids.count(sweep::run_id("a3c_generalize", e.at("params"), r.seed))) << r.seed;
  }
  EXPECT_EQ(experts, 5);
  for (const char* name : {"kong_generalization.json", "kong_generalization_egocentric.json",
                           "kong_generalization_long.json", "kong_generalization_select.json"})
    EXPECT_FALSE(
        sweep::expand(sweep::parse_sweep_config(sweep::read_json_file(dir + name), name)).empty());
}

TEST(A3cGeneralize, BadParametersAreNamed) {
  const auto dir = sweep::testing::scratch_dir();
  const auto expect_error = [&](const json& fixed, const std::string& words) {
    try {
      run(tiny_sweep(dir, fixed));
      ADD_FAILURE() << fixed.dump() << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(words), std::string::npos) << e.what();
    }
  };
  expect_error({{"train_start", 0}, {"test_start", 2}}, "overlap the training levels");
  expect_error({{"train_count", 0}, {"train_start", 0}, {"test_start", 5000}}, "overlap");
  expect_error({{"train_count", 0}, {"train_start", 5}}, "[0, 8) overlap the training levels [5,");
  expect_error({{"stop_at_test", 2.0}}, "'stop_at_test' = 2.0");
  expect_error({{"config", {{"env", {{"maps", json::array()}}}}}},
               "'config.env.maps' is set by the run");
  expect_error({{"expert", {{"store", "x"}}}}, "needs 'store'");
  expect_error({{"select_start", 4}, {"select_count", 8}},
               "validation levels [4, 12) overlap the test");
  expect_error({{"select_start", 96}, {"select_count", 8}}, "overlap the training levels [100,");
  expect_error({{"select_start", 50}, {"select_count", 8}, {"probe_every", 0}},
               "'select_count' > 0 needs 'probe_every' > 0");
}

}  // namespace
}  // namespace shoal::a3c
