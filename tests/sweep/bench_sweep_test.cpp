// The "bench" run kind: a throughput figure per record, its byte counts, its bad input, and a
// whole sweep of it with a log-x plot (the shape of sweeps/scaling.json, in miniature).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "batch_envs/config.h"
#include "core/error.h"
#include "sweep/runner.h"
#include "sweep/sweep.h"
#include "sweep_test_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;

json quick(json p) {
  p["seconds"] = 0.01;
  p["repetitions"] = 1;
  p["membw_mib"] = 8;
  return merge_config("bench", find_runner("bench").defaults, p);
}

// The engine bytes of a batch of n envs (engine_bytes_per_env times n).
double engine_bytes(const std::string& env, int64_t n, json config = json::object()) {
  const auto out = find_runner("bench").run(
      quick({{"env", env}, {"num_envs", n}, {"config", std::move(config)}}), 1, {});
  return out.metrics["engine_bytes_per_env"].get<double>() * static_cast<double>(n);
}

TEST(BenchRunner, ReportsThroughputAndTheEngineBytesPerEnv) {
  const auto& kind = find_runner("bench");
  EXPECT_FALSE(kind.deterministic);
  const auto out = kind.run(quick({{"env", "FishMaze-v0"}, {"num_envs", 1024}}), 1, {});
  EXPECT_FALSE(out.deterministic);
  const json& m = out.metrics;
  EXPECT_GT(m["steps_per_s"].get<double>(), 0);
  EXPECT_GT(m["membw_gbs"].get<double>(), 0);
  EXPECT_EQ(m["several_share"].get<double>(), 0);  // one thread
  EXPECT_GT(m["bytes_per_step"].get<double>(), 0);
  // A batch's storage is shared tables plus columns, and columns of whole cache lines grow by
  // the same bytes for every 1,024 envs more.
  const double a = engine_bytes("FishMaze-v0", 1024), b = engine_bytes("FishMaze-v0", 2048),
               c = engine_bytes("FishMaze-v0", 3072);
  EXPECT_GT(a, 0);
  EXPECT_DOUBLE_EQ(c - b, b - a);
  // Monster Kong pixels keep a 4 x 42 x 42 frame stack per env, at least.
  const json pixels = {{"obs", "pixels"}};
  EXPECT_GE(
      engine_bytes("MonsterKong-v0", 128, pixels) - engine_bytes("MonsterKong-v0", 64, pixels),
      64.0 * 4 * 42 * 42);
}

TEST(BenchRunner, BadParametersNameTheKey) {
  const auto& kind = find_runner("bench");
  auto message = [&](json p) {
    try {
      kind.validate(merge_config("bench", kind.defaults, p));
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message({{"threads", 0}}).find("'threads'"), std::string::npos);
  EXPECT_NE(message({{"num_envs", 0}}).find("'num_envs'"), std::string::npos);
  EXPECT_NE(message({{"seconds", -1.0}}).find("'seconds'"), std::string::npos);
  EXPECT_NE(message({{"adaptive", 1}}).find("'adaptive'"), std::string::npos);
}

TEST(BenchSweep, RecordsAreFlaggedAndThePlotHasALogAxis) {
  const auto dir = testing::scratch_dir();
  json c = {{"name", "scaling"},
            {"runner", "bench"},
            {"grid", {{"num_envs", {256, 4096}}, {"threads", {1, 2}}}},
            {"fixed", {{"seconds", 0.01}, {"repetitions", 1}, {"membw_mib", 8}}},
            {"seeds", {1}},
            {"out", (dir / "out").string()},
            {"plots", {{{"x", "num_envs"}, {"y", "steps_per_s"}, {"log_x", true}}}}};
  SweepOptions o;
  o.progress = false;
  const auto r = run_sweep(parse_sweep_config(c, "scaling.json"), o);
  EXPECT_EQ(r.executed, 4);
  EXPECT_EQ(r.failed, 0);
  int records = 0;
  for (const auto& f : std::filesystem::directory_iterator(dir / "out" / "runs")) {
    std::ifstream in(f.path());
    EXPECT_FALSE(json::parse(in).at("deterministic").get<bool>()) << f.path();
    ++records;
  }
  EXPECT_EQ(records, 4);
  std::ifstream svg(dir / "out" / "plots" / "steps_per_s_vs_num_envs.svg");
  std::stringstream text;
  text << svg.rdbuf();
  // Ticks at the powers of ten between 256 and 4,096, one series per thread count.
  EXPECT_NE(text.str().find(">1k<"), std::string::npos);
  EXPECT_NE(text.str().find("threads=2"), std::string::npos);
}

}  // namespace
}  // namespace shoal::sweep
