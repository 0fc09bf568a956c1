// Golden parameter hashes: short deterministic runs of the learners whose committed records claim
// to be redoable bit for bit (the one-worker `sync` A3C runs of the seed-scale curriculum
// experiment and the world-model sweeps), compared with tests/learners/golden_hashes.json
// (golden_hashes.h). Any change of a learner's arithmetic fails here until the hashes, and the
// records that depend on them, are updated in the same commit (docs/a3c.md and
// docs/world_model.md, "What determinism covers"). Each run also repeats at another thread count
// where the learner promises the same bits.
#include "learners/golden_hashes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "learners/world_model/config.h"
#include "learners/world_model/trainer.h"
#include "sweep/grid.h"
#include "sweep/sweep.h"
#include "sweep/sweep_test_util.h"
#include "sweep/worldmodel_sweep_util.h"

namespace shoal {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// The records each case's bits stand for.
const char* const kSymbolicRecords =
    "the symbolic,sync records of docs/results/seed003/ (table1, table2, rerun/)";
const char* const kConvRecords =
    "none yet: the committed conv,reference records are Hogwild, not deterministic; this case "
    "guards the pixel network's kernels (docs/a3c.md, \"Direct convolution kernels\")";
const char* const kWorldModelRecords = "docs/results/seed000/sweep/ and docs/world_model.md's runs";

// A3C pre-training on the 5 ladder concept maps as the seed-scale sweeps run it (their preset
// and RPP arm, a few thousand steps instead of 8 M), then fine-tuning from that expert on the
// target map. Every run is one worker: a function of its seed.
json pretrain_fixed(const std::string& preset, std::int64_t steps) {
  return {{"preset", preset},       {"category", "ladder"},
          {"variant", "rpp"},       {"steps", steps},
          {"eval_episodes", 4},     {"curve_points", 4},
          {"checkpoint_every", -1}, {"config", {{"log_interval_s", 1000}}}};
}

sweep::SweepReport run_sweep_in(const fs::path& out, const std::string& runner, const json& fixed,
                                int threads) {
  const json c = {{"name", "golden_" + runner},
                  {"runner", runner},
                  {"fixed", fixed},
                  {"seeds", {{"count", 1}, {"start", 3}}},
                  {"out", out.string()},
                  {"plots", json::array()}};
  sweep::SweepOptions o;
  o.progress = false;
  o.threads = threads;
  return sweep::run_sweep(sweep::parse_sweep_config(c, "golden.json"), o);
}

// The one record of a one-run sweep store.
json only_record(const fs::path& store) {
  const auto it = fs::directory_iterator(store / "runs");
  return sweep::read_json_file(it->path().string());
}

std::string pretrain_hash(const fs::path& out, const json& fixed, int threads) {
  const auto report = run_sweep_in(out, "a3c_pretrain", fixed, threads);
  EXPECT_EQ(report.failed, 0);
  const json r = only_record(out);
  sweep::testing::expect_deterministic_run(r);
  return r.at("metrics").at("params_hash").get<std::string>();
}

TEST(GoldenHashes, A3cSymbolicSyncPretrainAndFinetune) {
  const auto dir = sweep::testing::scratch_dir();
  const json pre = pretrain_fixed("symbolic,sync", 4000);
  const std::string expert = pretrain_hash(dir / "pretrain", pre, 1);
  // A3C's workers are its only threads: the sweep's engine threads must not matter.
  EXPECT_EQ(pretrain_hash(dir / "pretrain_2_threads", pre, 2), expert)
      << "the sweep's thread count changed a one-worker A3C run's parameters";
  testing::check_golden("a3c_pretrain symbolic,sync", expert, kSymbolicRecords);

  json fine = pre;
  for (const char* key : {"category", "variant"}) fine.erase(key);
  fine["target"] = "monster_kong/target.csv";
  fine["expert"] = {{"store", (dir / "pretrain").string()}, {"params", pre}};
  const auto report = run_sweep_in(dir / "finetune", "a3c_finetune", fine, 1);
  ASSERT_EQ(report.failed, 0);
  const json r = only_record(dir / "finetune");
  sweep::testing::expect_deterministic_run(r);
  EXPECT_EQ(r.at("metrics").at("expert").at("id"),
            only_record(dir / "pretrain").at("id"));  // started from that expert
  testing::check_golden("a3c_finetune symbolic,sync",
                        r.at("metrics").at("params_hash").get<std::string>(), kSymbolicRecords);
}

// The pixel network (direct convolution kernels, their weight gradient) on one worker.
TEST(GoldenHashes, A3cConvSyncPretrain) {
  const auto dir = sweep::testing::scratch_dir();
  testing::check_golden("a3c_pretrain conv,sync",
                        pretrain_hash(dir / "pretrain", pretrain_fixed("conv,sync", 3000), 1),
                        kConvRecords);
}

// The world model at the thesis' sizes (the defaults: latent 128, 32 channels, goal head 256)
// on the toy glyph images, which have MNIST's shape, for 2,000 subsequences of up to 4 steps:
// two rounds of the author's pipeline (games, buffer, batches of 16, Adam, clipping).
std::string world_model_hash(const std::string& data_dir, int threads) {
  const json c = {{"data_dir", data_dir},
                  {"ops", "complex"},
                  {"samples", 2000},
                  {"lr", 1e-3},
                  {"initial_games", 40},
                  {"round_subsequences", 1000},
                  {"seed", 3},
                  {"threads", threads},
                  {"eval_every_rounds", 0},
                  {"checkpoint_every_rounds", 0},
                  {"progress", false},
                  {"log", ""},
                  {"checkpoint", ""}};
  wm::Trainer t(wm::parse_config(c));
  t.run();
  EXPECT_EQ(t.samples(), 2000);
  return testing::params_hash(t.params());
}

TEST(GoldenHashes, WorldModelTraining) {
  const auto data = sweep::testing::write_glyph_data(sweep::testing::scratch_dir());
  const std::string one = world_model_hash(data, 1);
  // The trainer sums its chunks' gradients in chunk order: bit-identical for any thread count.
  EXPECT_EQ(world_model_hash(data, 2), one) << "2 threads trained to other parameters than 1";
  testing::check_golden("worldmodel complex", one, kWorldModelRecords);
}

}  // namespace
}  // namespace shoal
