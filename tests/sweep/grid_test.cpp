// Sweep config parsing and expansion: order, ids, and errors that name the key.
#include "sweep/grid.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "sweep_test_util.h"
#include "test_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;
using shoal::testing::error_message;

json base_config() {
  return json::parse(R"({"name": "t", "runner": "test_poly",
    "grid": {"b": [1, 2, 3], "a": [0.5, 2.0]}, "seeds": [7, 8]})");
}

TEST(SweepGrid, ExpansionOrderIsSortedKeysLastFastestSeedsInnermost) {
  testing::register_test_runner();
  const auto runs = expand(parse_sweep_config(base_config(), "t.json"));
  ASSERT_EQ(runs.size(), 12u);
  // Keys sorted: a, b; b varies fastest; seeds innermost.
  std::vector<std::tuple<double, int, uint64_t>> want;
  for (double a : {0.5, 2.0})
    for (int b : {1, 2, 3})
      for (uint64_t s : {7u, 8u}) want.emplace_back(a, b, s);
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].index, static_cast<int64_t>(i));
    EXPECT_EQ(runs[i].params["a"].get<double>(), std::get<0>(want[i]));
    EXPECT_EQ(runs[i].params["b"].get<int>(), std::get<1>(want[i]));
    EXPECT_EQ(runs[i].seed, std::get<2>(want[i]));
  }
  // The seeds of a configuration share its config id; every run id is distinct.
  EXPECT_EQ(runs[0].config_id, runs[1].config_id);
  EXPECT_NE(runs[1].config_id, runs[2].config_id);
  std::set<std::string> ids;
  for (const auto& r : runs) ids.insert(r.id);
  EXPECT_EQ(ids.size(), runs.size());
}

TEST(SweepGrid, IdsAreStableAndIndependentOfKeyOrderAndGridShape) {
  testing::register_test_runner();
  // FNV-1a 64 reference values ("" and "a").
  EXPECT_EQ(stable_hash(""), "cbf29ce484222325");
  EXPECT_EQ(stable_hash("a"), "af63dc4c8601ec8c");
  // The same run written with other key order, as a fixed value, or in a larger grid keeps its
  // id: ids depend on (runner, params, seed) only.
  const auto a = expand(parse_sweep_config(base_config(), "a.json"));
  const auto b = expand(parse_sweep_config(json::parse(R"({"seeds": {"count": 1, "start": 8},
    "fixed": {"a": 0.5}, "grid": {"b": [1, 9]}, "runner": "test_poly", "name": "other"})"),
                                           "b.json"));
  EXPECT_EQ(b[0].id, a[1].id);
  EXPECT_EQ(b[0].config_id, a[1].config_id);
  // A pinned value: changing how ids are computed would orphan every stored sweep.
  EXPECT_EQ(a[0].id, stable_hash("test_poly\n{\"a\":0.5,\"b\":1}\nseed 7"));
}

TEST(SweepGrid, SeedsAsCountAndStart) {
  testing::register_test_runner();
  auto c = base_config();
  c["seeds"] = {{"count", 3}, {"start", 10}};
  EXPECT_EQ(parse_sweep_config(c, "t").seeds, (std::vector<uint64_t>{10, 11, 12}));
  c.erase("grid");
  EXPECT_EQ(expand(parse_sweep_config(c, "t")).size(), 3u);  // no grid: one configuration
}

// `exclude` drops the runs of matching grid points and keeps the others' order and ids.
TEST(SweepGrid, ExcludedPointsAreLeftOutAndTheRestKeepTheirIds) {
  testing::register_test_runner();
  const auto full = expand(parse_sweep_config(base_config(), "t.json"));
  auto c = base_config();
  c["exclude"] = json::parse(R"([{"a": 2.0, "b": 3}, {"b": 1}])");
  const auto runs = expand(parse_sweep_config(c, "t.json"));
  // 12 runs, less b = 1 (4 runs) and (a 2.0, b 3) (2 runs).
  ASSERT_EQ(runs.size(), 6u);
  std::vector<std::string> want;
  for (const auto& r : full) {
    const bool drop = r.params["b"] == 1 || (r.params["a"] == 2.0 && r.params["b"] == 3);
    if (!drop) want.push_back(r.id);
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    EXPECT_EQ(runs[i].index, static_cast<int64_t>(i));
    EXPECT_EQ(runs[i].id, want[i]);
  }
}

// A folder given as the config (`shoal sweep DIRECTORY`) is named as one, not parsed as JSON.
TEST(SweepGrid, AConfigPathThatIsAFolderIsAFileErrorSayingSo) {
  const auto dir =
      std::filesystem::path(shoal::testing::write_temp_file("x.json", "{}")).parent_path();
  const auto msg = error_message<FileError>([&] { load_sweep_config(dir.string()); });
  EXPECT_NE(msg.find(dir.string() + ": is a directory; expected a file"), std::string::npos) << msg;
  const auto missing = (dir / "missing.json").string();
  const auto gone = error_message<FileError>([&] { load_sweep_config(missing); });
  EXPECT_NE(gone.find(missing + ": cannot open"), std::string::npos) << gone;
}

// Each bad config must fail with a ConfigError whose message names the key.
TEST(SweepGrid, BadConfigsNameTheKey) {
  testing::register_test_runner();
  auto message = [](const json& c) {
    return error_message<ConfigError>([&] { parse_sweep_config(c, "bad.json"); });
  };
  auto with = [](const char* key, json value) {
    json c = base_config();
    c[key] = std::move(value);
    return c;
  };
  EXPECT_NE(message(with("sedes", 1)).find("unknown key 'sedes'"), std::string::npos);
  EXPECT_NE(message(with("name", 3)).find("'name'"), std::string::npos);
  EXPECT_NE(message(with("runner", "nope")).find("unknown runner 'nope'"), std::string::npos);
  EXPECT_NE(message(with("grid", json{{"a", json::array()}})).find("'grid.a' is empty"),
            std::string::npos);
  EXPECT_NE(message(with("grid", json{{"a", 1.0}})).find("'grid.a'"), std::string::npos);
  EXPECT_NE(message(with("grid", json{{"a", {1.0, 1.0}}})).find("'grid.a' lists 1.0 twice"),
            std::string::npos);
  EXPECT_NE(message(with("fixed", json{{"a", 1.0}})).find("'a' is both in 'grid' and in 'fixed'"),
            std::string::npos);
  EXPECT_NE(message(with("seeds", json::array())).find("'seeds' is empty"), std::string::npos);
  EXPECT_NE(message(with("seeds", {1, -2})).find("'seeds[1]'"), std::string::npos);
  EXPECT_NE(message(with("seeds", {1, 1})).find("seed 1 is listed twice"), std::string::npos);
  EXPECT_NE(message(with("seeds", json{{"cnt", 2}})).find("'seeds.cnt'"), std::string::npos);
  EXPECT_NE(message(with("num_threads", "2")).find("'num_threads'"), std::string::npos);
  EXPECT_NE(
      message(with("plots", json::array({{{"x", "b"}, {"y", "y"}}, {{"x", "q"}, {"y", "y"}}})))
          .find("'plots[1].x' = \"q\" is not a grid key"),
      std::string::npos);
  EXPECT_NE(message(with("plots", json::parse(R"([{"x": "b", "y": "y", "log_x": 1}])")))
                .find("'plots[0]' = {\"log_x\":1,\"x\":\"b\",\"y\":\"y\"} must be"),
            std::string::npos);
  {
    json c = base_config();
    c["grid"]["a"] = {-1.0, 2.0};
    c["plots"] = json::parse(R"([{"x": "a", "y": "y", "log_x": true}])");
    EXPECT_NE(message(c).find("'plots[0]': log_x needs positive values of 'a', got -1.0"),
              std::string::npos);
    c["grid"]["a"] = {0.5, 2.0};
    EXPECT_TRUE(parse_sweep_config(c, "t.json").plots.at(0).log_x);
  }
  // Run parameters are checked against the runner's defaults before anything runs.
  EXPECT_NE(message(with("fixed", json{{"c", 1}})).find("unknown config key 'c'"),
            std::string::npos);
  EXPECT_NE(message(with("grid", json{{"b", {1, "two"}}})).find("'b' = \"two\" must be an integer"),
            std::string::npos);
  EXPECT_NE(message(with("exclude", json{{"b", 1}})).find("'exclude' must be a list"),
            std::string::npos);
  EXPECT_NE(message(with("exclude", json::parse(R"([{"c": 1}])")))
                .find("'exclude[0].c' is not a grid key"),
            std::string::npos);
  EXPECT_NE(message(with("exclude", json::parse(R"([{"b": 1}, {"b": 4}])")))
                .find("'exclude[1].b' = 4 is not one of the grid's values"),
            std::string::npos);
  EXPECT_NE(message(with("exclude", json::parse(R"([{"a": 0.5}, {"a": 2.0}])")))
                .find("'exclude' leaves no run"),
            std::string::npos);
  json missing = base_config();
  missing.erase("seeds");
  EXPECT_NE(message(missing).find("missing key 'seeds'"), std::string::npos);
  // The file name leads the message.
  EXPECT_EQ(message(with("sedes", 1)).rfind("sweep config bad.json: ", 0), 0u);
}

}  // namespace
}  // namespace shoal::sweep
