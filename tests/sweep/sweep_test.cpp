// Whole sweeps in process: resume after lost records, failed runs, and the built-in run kinds
// (deterministic in their seed, independent of the thread count).
#include "sweep/sweep.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "sweep/store.h"
#include "sweep_test_util.h"
#include "test_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;

SweepConfig poly_config(const std::filesystem::path& out, json grid_b) {
  testing::register_test_runner();
  json c = {{"name", "poly"},
            {"runner", "test_poly"},
            {"grid", {{"a", {1.0, 2.0}}, {"b", grid_b}}},
            {"seeds", {{"count", 3}}},
            {"out", out.string()}};
  return parse_sweep_config(c, "poly.json");
}

SweepOptions quiet() {
  SweepOptions o;
  o.progress = false;
  return o;
}

TEST(SweepRun, ResumeSkipsStoredRunsAndReproducesRecords) {
  const auto dir = testing::scratch_dir();
  const auto config = poly_config(dir / "out", {0, 5});
  const auto first = run_sweep(config, quiet());
  EXPECT_EQ(first.total, 12);
  EXPECT_EQ(first.executed, 12);
  const auto reference = testing::records_without_timing(dir / "out");
  ASSERT_EQ(reference.size(), 12u);
  EXPECT_EQ(reference[4]["metrics"]["y"], 1.0 * 1 + 5);  // a=1, b=5, seed 1

  // Lose three records; the rerun executes exactly those.
  const auto runs = expand(config);
  for (int i : {0, 5, 11}) std::filesystem::remove(dir / "out" / "runs" / (runs[i].id + ".json"));
  const auto second = run_sweep(config, quiet());
  EXPECT_EQ(second.skipped, 9);
  EXPECT_EQ(second.executed, 3);
  EXPECT_EQ(testing::records_without_timing(dir / "out"), reference);
  // A third run has nothing to do.
  EXPECT_EQ(run_sweep(config, quiet()).executed, 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "aggregate.csv"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "plots" / "y_vs_a.svg"));
}

TEST(SweepRun, FailedRunsAreReportedNotStored) {
  const auto dir = testing::scratch_dir();
  const auto config = poly_config(dir / "out", {-1, 2});
  const auto r = run_sweep(config, quiet());
  EXPECT_EQ(r.failed, 6);
  EXPECT_EQ(testing::count_record_files(dir / "out"), 6u);
  EXPECT_EQ(testing::records_without_timing(dir / "out").size(), 6u);
}

TEST(SweepRun, DryRunWritesNothing) {
  const auto dir = testing::scratch_dir();
  auto o = quiet();
  o.dry_run = true;
  ::testing::internal::CaptureStdout();
  run_sweep(poly_config(dir / "out", {0}), o);
  const std::string text = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(text.find("6 runs (2 configurations x 3 seeds)"), std::string::npos) << text;
  EXPECT_FALSE(std::filesystem::exists(dir / "out"));
}

// The metrics of a run kind depend on its parameters and seed only, not on the threads.
json metrics_of(const std::string& runner, const json& params, uint64_t seed, int threads) {
  const auto& kind = find_runner(runner);
  json merged = kind.defaults;
  for (const auto& [k, v] : params.items()) merged[k] = v;
  return kind.run(merged, seed, RunContext{threads}).metrics;
}

TEST(SweepRunners, RolloutIsDeterministicAndThreadIndependent) {
  const json p = {{"env", "FishMaze-v0"}, {"num_envs", 300}, {"steps", 200}};
  const json m1 = metrics_of("rollout", p, 3, 1);
  EXPECT_EQ(m1, metrics_of("rollout", p, 3, 2));
  EXPECT_NE(m1, metrics_of("rollout", p, 4, 1));
  EXPECT_EQ(m1["env_steps"], 300 * 200);
  EXPECT_GT(m1["episodes"].get<int64_t>(), 0);
  EXPECT_GT(m1["mean_length"].get<double>(), 0);
  const json cart =
      metrics_of("rollout", {{"env", "CartPole-v1"}, {"num_envs", 64}, {"steps", 100}}, 0, 2);
  // A random CartPole policy keeps the pole up for about 22 steps.
  EXPECT_GT(cart["mean_length"].get<double>(), 10);
  EXPECT_LT(cart["mean_length"].get<double>(), 40);
  EXPECT_DOUBLE_EQ(cart["mean_return"].get<double>(), cart["mean_length"].get<double>());
}

TEST(SweepRunners, NextingReportsEveryLearner) {
  const json p = {{"repeats", 1}, {"trials", 2}, {"methods", {"nexting", "TD(0)"}}};
  const json m = metrics_of("nexting", p, 1, 1);
  EXPECT_EQ(m, metrics_of("nexting", p, 1, 2));
  ASSERT_EQ(m.size(), 2u);
  EXPECT_EQ(m["nexting"]["errors_per_trial"].size(), 2u);
  EXPECT_DOUBLE_EQ(m["TD(0)"]["final_errors"].get<double>(),
                   m["TD(0)"]["errors_per_trial"][1].get<double>());
  const auto msg = shoal::testing::error_message<ConfigError>([&] {
    metrics_of("nexting", {{"methods", {"TD(2)"}}}, 1, 1);
  });
  EXPECT_NE(msg.find("'methods' lists \"TD(2)\""), std::string::npos) << msg;
}

}  // namespace
}  // namespace shoal::sweep
