// The "worldmodel" run kind: bad values rejected before anything runs, naming the key; metrics a
// pure function of (parameters, seed) whatever the thread count; a tiny sweep end to end with
// the thesis-table files it writes.
#include <gtest/gtest.h>

#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "learners/world_model/evaluate.h"
#include "learners/world_model/split.h"
#include "learners/world_model/trainer.h"
#include "sweep/grid.h"
#include "sweep/sweep.h"
#include "sweep/worldmodel_runner.h"
#include "sweep_test_util.h"
#include "test_util.h"
#include "worldmodel_sweep_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;

json sweep_json(const std::filesystem::path& out, const std::string& data) {
  return {{"name", "wm"},
          {"runner", "worldmodel"},
          {"grid", {{"game", {"linear", "complex"}}, {"h_max", {1, 3}}}},
          {"fixed", testing::tiny_worldmodel_params(data)},
          {"seeds", {1}},
          {"num_threads", 1},
          {"out", out.string()}};
}

std::string config_error(const json& j) {
  return shoal::testing::error_message<ConfigError>([&] { parse_sweep_config(j, "wm.json"); });
}

TEST(SweepWorldModel, BadValuesAreRejectedBeforeAnythingRunsNamingTheKey) {
  const auto dir = testing::scratch_dir();
  const json good = sweep_json(dir / "out", "/nonexistent");
  parse_sweep_config(good, "wm.json");  // valid: the data set is only read when a run starts
  struct Case {
    const char* where;  // "fixed" or "grid"
    const char* key;
    json value;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"grid", "game", {"linear", "chess"}, "'game' = \"chess\""},
      {"grid", "h_max", {0, 3}, "'h_max' = 0 is out of range"},
      {"fixed", "samples", 0, "'samples' = 0 is out of range"},
      {"fixed", "samples", -5, "'samples' = -5 is out of range"},
      {"fixed", "lr", 0.0, "'lr' = 0.0 must be > 0"},
      {"fixed", "eval_games", 0, "'eval_games' = 0 is out of range"},
      {"fixed", "split", "test", "'split' = \"test\""},
      {"fixed", "learner", {{"h_max", 2}}, "'learner.h_max' is set by the run"},
      {"fixed", "learner", {{"latnt", 2}}, "unknown config key 'latnt'"},
      {"fixed", "time_budget_s", 60, "unknown config key 'time_budget_s'"},
  };
  for (const auto& c : cases) {
    json j = good;
    j[c.where][c.key] = c.value;
    const std::string msg = config_error(j);
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.key << ": " << msg;
    EXPECT_NE(msg.find("wm.json"), std::string::npos) << msg;
  }
}

TEST(SweepWorldModel, MetricsArePureInSeedAndThreads) {
  const auto dir = testing::scratch_dir();
  const auto& kind = find_runner("worldmodel");
  json p = kind.defaults;
  const json tiny = testing::tiny_worldmodel_params(testing::write_glyph_data(dir));
  for (const auto& [k, v] : tiny.items()) p[k] = v;
  p["h_max"] = 2;
  const json m1 = kind.run(p, 4, RunContext{1}).metrics;
  const json m2 = kind.run(p, 4, RunContext{2}).metrics;
  EXPECT_EQ(m1, m2);
  EXPECT_NE(m1, kind.run(p, 5, RunContext{1}).metrics);
  EXPECT_EQ(m1["split"], "holdout");
  EXPECT_EQ(m1["train_images"], 100);
  EXPECT_EQ(m1["eval_images"], 20);
  EXPECT_EQ(m1["game"], "complex");
  EXPECT_EQ(m1["h_max"], 2);
  EXPECT_EQ(m1["samples"], 1600);  // the budget, a whole number of batches of 32
  EXPECT_EQ(m1["games"], 60);
  EXPECT_DOUBLE_EQ(m1["success"].get<double>(), m1["successes"].get<double>() / 60.0);
  ASSERT_EQ(m1["nmi"].size(), 4u);
  for (const auto& v : m1["nmi"]) {
    EXPECT_GE(v.get<double>(), 0.0);
    EXPECT_LE(v.get<double>(), 1.0);
  }
}

std::vector<std::string> lines_of(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::vector<std::string> lines;
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  return lines;
}

TEST(SweepWorldModel, TinySweepWritesTheTableFiles) {
  const auto dir = testing::scratch_dir();
  const SweepConfig config =
      parse_sweep_config(sweep_json(dir / "out", testing::write_glyph_data(dir)), "wm.json");
  SweepOptions o;
  o.progress = false;
  const SweepReport r = run_sweep(config, o);
  EXPECT_EQ(r.total, 4);
  EXPECT_EQ(r.executed, 4);
  EXPECT_EQ(r.failed, 0);
  const auto success = lines_of(dir / "out" / "success.csv");
  ASSERT_EQ(success.size(), 5u);
  EXPECT_EQ(success[0], "game,h_max,success,games,samples,train_seconds,author,split,seeds");
  // Sorted by game then h_max; the author's column from the thesis' table.
  EXPECT_EQ(success[1].rfind("complex,1,", 0), 0u) << success[1];
  EXPECT_NE(success[1].find(",0.432,holdout,1"), std::string::npos) << success[1];
  EXPECT_EQ(success[4].rfind("linear,3,", 0), 0u) << success[4];
  EXPECT_NE(success[4].find(",0.794,holdout,1"), std::string::npos) << success[4];
  const auto nmi = lines_of(dir / "out" / "nmi.csv");
  ASSERT_EQ(nmi.size(), 1u + 4u * 4u);  // 4 cells x steps 0..3
  EXPECT_EQ(nmi[0], "game,h_max,step,nmi,author,split");
  // complex h_max 3, step 2: the author's 0.120.
  bool found = false;
  for (const auto& l : nmi)
    if (l.rfind("complex,3,2,", 0) == 0) found = l.find(",0.12,holdout") != std::string::npos;
  EXPECT_TRUE(found);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "success.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "nmi_complex.svg"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "nmi_linear.svg"));
  // Each run keeps its trained model (and no resume file): evaluating it again with the record's
  // seed (and the NMI seed the sweep derives from it, as `shoal worldmodel eval --seed` does)
  // gives the record's success and NMI.
  std::ifstream results(dir / "out" / "results.jsonl");
  int records = 0;
  for (std::string line; std::getline(results, line); ++records) {
    const json rec = json::parse(line);
    const auto art = dir / "out" / "artifacts" / rec.at("id").get<std::string>();
    EXPECT_FALSE(std::filesystem::exists(art / "resume.ckpt")) << art;
    const wm::LoadedModel loaded = wm::load_world_model((art / "model.ckpt").string());
    EXPECT_EQ(loaded.meta.at("samples"), rec.at("metrics").at("samples"));
    const wm::DataSplit split = wm::load_data_split(loaded.config.data_dir, loaded.config.split);
    wm::ModelEvalOptions eo;
    eo.games = rec.at("params").at("eval_games").get<int>();
    eo.depth = 5;
    eo.seed = rec.at("seed").get<std::uint64_t>();
    const json& p = rec.at("params");
    eo.nmi_sequences = p.at("nmi_sequences").get<std::int64_t>();
    eo.nmi_steps = p.at("nmi_steps").get<std::int64_t>();
    eo.kmeans.restarts = p.at("kmeans_restarts").get<std::int64_t>();
    eo.kmeans.max_iterations = p.at("kmeans_iterations").get<std::int64_t>();
    eo.kmeans.seed = eo.seed;
    eo.nmi_seed = worldmodel_nmi_seed(eo.seed);
    wm::GameSource source(loaded.config.ops, wm::evaluation_pool(split, "held-out"),
                          loaded.config.max_game_steps, 1);
    const wm::ModelEval ev = wm::evaluate_model(*loaded.model, loaded.params.data(), source, eo);
    EXPECT_EQ(ev.planner.success_rate(), rec.at("metrics").at("success").get<double>())
        << rec.dump();
    ASSERT_TRUE(ev.nmi.has_value());
    EXPECT_EQ(json(ev.nmi->nmi), rec.at("metrics").at("nmi")) << rec.dump();
    // Another NMI seed draws other sequences (the seed matters, so the check above means
    // something).
    eo.nmi_seed = eo.seed;
    EXPECT_NE(json(wm::evaluate_model(*loaded.model, loaded.params.data(), source, eo).nmi->nmi),
              rec.at("metrics").at("nmi"));
  }
  EXPECT_EQ(records, 4);
  // A rerun finds everything stored and rewrites the same table.
  const SweepReport again = run_sweep(config, o);
  EXPECT_EQ(again.skipped, 4);
  EXPECT_EQ(lines_of(dir / "out" / "success.csv"), success);
}

}  // namespace
}  // namespace shoal::sweep
