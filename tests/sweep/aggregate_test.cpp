// Aggregation of records per configuration: flattening, summaries, the CSV and the plots.
#include "sweep/aggregate.h"

#include <gtest/gtest.h>

#include <cmath>

#include "core/error.h"
#include "sweep_test_util.h"
#include "test_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;

TEST(SweepAggregate, FlattenNumbers) {
  const auto f = flatten_numbers(
      json::parse(R"({"a": 1, "b": {"c": [2.5, 3], "d": true, "s": "x"}, "n": null})"));
  const std::map<std::string, double> want{{"a", 1}, {"b.c[0]", 2.5}, {"b.c[1]", 3}, {"b.d", 1}};
  EXPECT_EQ(f, want);
}

TEST(SweepAggregate, PerConfigurationSummariesAndCsv) {
  testing::register_test_runner();
  const auto config = parse_sweep_config(
      json::parse(R"({"name": "agg", "runner": "test_poly", "grid": {"a": [1.0, 3.0]},
                      "fixed": {"label": "a,b"}, "seeds": [1, 2, 3]})"),
      "agg.json");
  const auto runs = expand(config);
  // Records made by hand: y = a * seed; the second configuration misses seed 3.
  std::map<std::string, json> records;
  for (const auto& r : runs) {
    if (r.index == 5) continue;
    records[r.id] = {{"id", r.id},
                     {"metrics", {{"y", r.params["a"].get<double>() * r.seed}}},
                     {"timing", {{"wall_s", 0.5}}}};
  }
  const auto agg = aggregate(runs, records);
  ASSERT_EQ(agg.size(), 2u);
  EXPECT_EQ(agg[0].runs, 3);
  EXPECT_DOUBLE_EQ(agg[0].metrics.at("y").mean, 2.0);
  EXPECT_DOUBLE_EQ(agg[0].metrics.at("y").std, 1.0);
  EXPECT_NEAR(agg[0].metrics.at("y").ci95, 4.30265272974946 / std::sqrt(3.0), 1e-9);
  EXPECT_EQ(agg[1].runs, 2);
  EXPECT_DOUBLE_EQ(agg[1].metrics.at("y").mean, 4.5);
  EXPECT_DOUBLE_EQ(agg[1].metrics.at("timing.wall_s").mean, 0.5);

  const auto dir = testing::scratch_dir();
  write_aggregate_csv((dir / "a.csv").string(), config, agg);
  const std::string csv = testing::read_file(dir / "a.csv");
  const std::string header =
      "config_id,a,runs,timing.wall_s_mean,timing.wall_s_std,timing.wall_s_ci95,y_mean,y_std,"
      "y_ci95\n";
  EXPECT_EQ(csv.substr(0, header.size()), header);
  EXPECT_NE(csv.find(agg[0].config_id + ",1.0,3,0.5,0,0,2,1,2.484137712\n"), std::string::npos)
      << csv;

  // Default plots: every metric against the numeric grid key a.
  const auto files = write_plots((dir / "plots").string(), config, agg);
  ASSERT_EQ(files.size(), 2u);
  EXPECT_NE(testing::read_file(files[1]).find("<svg"), std::string::npos);
  SweepConfig bad = config;
  bad.plots = {{"a", "nope"}};
  bad.plots_given = true;
  const auto msg = shoal::testing::error_message<ConfigError>(
      [&] { write_plots((dir / "plots").string(), bad, agg); });
  EXPECT_NE(msg.find("plot y = \"nope\""), std::string::npos) << msg;
}

}  // namespace
}  // namespace shoal::sweep
