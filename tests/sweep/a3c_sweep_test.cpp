// The A3C run kinds: the committed miniature of the curriculum experiment end to end
// (pre-training -> fine-tuning -> tables, curves, heat maps), an expert that is not there, bad
// parameters named before anything runs, and the real `shoal sweep` killed inside a run and
// rerun: the run resumes from its checkpoint and ends with the uninterrupted run's metrics.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <set>
#include <thread>

#include "core/error.h"
#include "io/text_file.h"
#include "learners/a3c/a3c_config.h"
#include "learners/a3c/evaluate.h"
#include "learners/a3c/experiment.h"
#include "learners/nn/checkpoint.h"
#include "sweep/a3c_runner.h"
#include "sweep/grid.h"
#include "sweep/store.h"
#include "sweep/sweep.h"
#include "sweep_test_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

const std::string kData = SHOAL_TEST_DATA_DIR;
const std::string kSweeps = std::string(SHOAL_TEST_DATA_DIR) + "/../../sweeps";

// The committed config with its repository-relative map paths made absolute and its folders
// (own and expert's) moved into `dir`.
json committed(const std::string& name, const fs::path& dir) {
  json c = read_json_file(kSweeps + "/" + name);
  std::string text = c.dump();
  for (const std::string map : {"kong_tiny_near.csv", "kong_tiny.csv"}) {
    const std::string from = "\"tests/data/" + map + "\"", to = "\"" + kData + "/" + map + "\"";
    for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size()))
      text.replace(at, from.size(), to);
  }
  const std::string store = "\"sweep_out/a3c_miniature_pretrain\"";
  if (const auto at = text.find(store); at != std::string::npos)
    text.replace(at, store.size(), "\"" + (dir / "pretrain").string() + "\"");
  c = json::parse(text);
  c["out"] = (dir / (c["runner"] == "a3c_pretrain" ? "pretrain" : "finetune")).string();
  return c;
}

SweepReport run(const json& c) {
  SweepOptions o;
  o.progress = false;
  return run_sweep(parse_sweep_config(c, "test"), o);
}

TEST(SweepA3c, MiniatureEndToEnd) {
  const auto dir = testing::scratch_dir();
  const auto pre = run(committed("a3c_miniature_pretrain.json", dir));
  EXPECT_EQ(pre.executed, 3);
  EXPECT_EQ(pre.failed, 0);
  const auto fine = run(committed("a3c_miniature_finetune.json", dir));
  EXPECT_EQ(fine.executed, 6);
  ASSERT_EQ(fine.failed, 0);

  // Pre-training: the expert artifact of every run, table 1 per arm.
  const json t1 = read_json_file((dir / "pretrain" / "table1.json").string());
  const json& near = t1.at("setups").at("mlp").at("near RPP");
  ASSERT_EQ(near.at("runs").size(), 3u);
  for (const auto& r : near.at("runs")) {
    EXPECT_TRUE(
        fs::exists(dir / "pretrain" / "artifacts" / r.at("id").get<std::string>() / "final.ckpt"));
    EXPECT_FALSE(
        fs::exists(dir / "pretrain" / "artifacts" / r.at("id").get<std::string>() / "resume.ckpt"));
    // One worker: a function of the seed (table 1 copies the record's mark, sweep/build_id.h).
    EXPECT_EQ(r.at("deterministic").get<bool>(), testing::clean_build());
    EXPECT_GE(r.at("pretrain_success").get<double>(), 0.0);
  }

  // Fine-tuning: both arms with per-seed steps (or censored), the expert's pre-training and the
  // tests against the baseline.
  const json t2 = read_json_file((dir / "finetune" / "table2.json").string());
  const json& setup = t2.at("setups").at("mlp");
  ASSERT_TRUE(setup.contains("baseline"));
  ASSERT_TRUE(setup.contains("near RPP"));
  const json& expert = setup.at("near RPP");
  EXPECT_EQ(expert.at("n"), 3);
  EXPECT_EQ(expert.at("runs").size(), 3u);
  EXPECT_EQ(expert.at("pretrain_success").size(), 3u);
  for (const char* test : {"welch_baseline_minus_arm", "mann_whitney", "gehan"})
    EXPECT_TRUE(expert.at("vs_baseline").contains(test)) << test;
  for (const auto& r : expert.at("runs")) {
    const json& s = r.at("steps_to_threshold");
    EXPECT_TRUE(s.is_number_integer() || (s.is_object() && s.at("censored_at") == 6000)) << s;
    EXPECT_EQ(r.at("expert").at("seed"), r.at("seed"));  // fine-tuning seed s uses expert s
    EXPECT_EQ(r.at("target").get<std::string>(), kData + "/kong_tiny.csv");
  }
  const std::string csv = testing::read_file(dir / "finetune" / "table2.csv");
  EXPECT_NE(csv.find("\nmlp,baseline,3,"), std::string::npos) << csv;
  EXPECT_NE(csv.find("\nmlp,near RPP,3,"), std::string::npos) << csv;
  for (const char* f : {"curves_target_mlp_baseline.svg", "curves_target_mlp_near_RPP.svg",
                        "heatmap_mlp_baseline.png", "heatmap_mlp_near_RPP.png",
                        "heatmap_mlp_near_RPP_before_finetuning.png"})
    EXPECT_TRUE(fs::exists(dir / "finetune" / f)) << f;
  EXPECT_EQ(
      std::distance(fs::directory_iterator(dir / "finetune" / "logs"), fs::directory_iterator{}),
      6);

  // A rerun executes nothing and rewrites the same tables.
  const auto again = run(committed("a3c_miniature_finetune.json", dir));
  EXPECT_EQ(again.executed, 0);
  EXPECT_EQ(read_json_file((dir / "finetune" / "table2.json").string()), t2);
}

TEST(SweepA3c, MissingExpertIsAFailedRunNamingTheRecord) {
  const auto dir = testing::scratch_dir();
  const SweepConfig c = parse_sweep_config(committed("a3c_miniature_finetune.json", dir), "test");
  const auto runs = expand(c);
  // Run 3 is the first expert run (baseline seeds 1..3 come first); no pre-training was run.
  ASSERT_FALSE(runs[3].params.at("expert").empty());
  const json record = execute_run(c, runs[3], RunContext{1, (dir / "finetune").string(), ""}, 0);
  ASSERT_TRUE(record.contains("error"));
  const std::string msg = record["error"];
  EXPECT_NE(msg.find("expert not found"), std::string::npos) << msg;
  EXPECT_NE(msg.find((dir / "pretrain" / "runs").string()), std::string::npos) << msg;
}

// Expert checkpoints are not committed: on a machine with the records only, a deterministic
// expert is trained again and must give the recorded parameters; a record whose hash disagrees,
// or whose run was not deterministic, is an error naming it.
TEST(SweepA3c, AbsentExpertCheckpointIsTrainedAgainToTheRecordedBits) {
  const auto dir = testing::scratch_dir();
  const json pre_cfg = committed("a3c_miniature_pretrain.json", dir);
  json one_seed = pre_cfg;
  one_seed["seeds"] = {{"count", 1}, {"start", 1}};
  ASSERT_EQ(run(one_seed).executed, 1);
  const SweepConfig fine = parse_sweep_config(committed("a3c_miniature_finetune.json", dir), "t");
  const auto runs = expand(fine);
  const SweepRun& expert_run = runs[3];  // the first expert run, seed 1
  ASSERT_EQ(expert_run.seed, 1u);
  const std::string id = a3c_expert_run_id(expert_run.params, 1);
  const fs::path ckpt = dir / "pretrain" / "artifacts" / id / "final.ckpt";
  const fs::path rec = dir / "pretrain" / "runs" / (id + ".json");
  const std::string original = testing::read_file(ckpt);
  const RunContext ctx{1, (dir / "finetune").string(), ""};
  const json with_original = execute_run(fine, expert_run, ctx, 0);
  ASSERT_FALSE(with_original.contains("error")) << with_original.dump();

  fs::remove_all(dir / "pretrain" / "artifacts");
  const json redone = execute_run(fine, expert_run, ctx, 0);
  ASSERT_FALSE(redone.contains("error")) << redone.dump();
  EXPECT_EQ(testing::read_file(ckpt), original);
  EXPECT_EQ(redone.at("metrics"), with_original.at("metrics"));

  const json good = read_json_file(rec.string());
  const auto fails_with = [&](const json& record, const std::string& want) {
    fs::remove_all(dir / "pretrain" / "artifacts");
    write_file_atomically(rec.string(), record.dump());
    const json r = execute_run(fine, expert_run, ctx, 0);
    ASSERT_TRUE(r.contains("error")) << want;
    const std::string msg = r.at("error");
    EXPECT_NE(msg.find(want), std::string::npos) << msg;
    EXPECT_NE(msg.find(rec.string()), std::string::npos) << msg;
  };
  json bad_hash = good;
  bad_hash["metrics"]["params_hash"] = "0123456789abcdef";
  fails_with(bad_hash, "trained again gives parameters");
  json not_deterministic = good;
  not_deterministic["deterministic"] = false;
  not_deterministic.erase("run_deterministic");
  fails_with(not_deterministic, "was not deterministic, so it cannot be redone");
  // A record that says "deterministic": true but was written by a dirty tree of another build
  // (as every symbolic record of the seed-scale curriculum stores was) is refused before any
  // training: no build can be sure to give its bits.
  json dirty = good;
  dirty["deterministic"] = true;
  dirty.erase("run_deterministic");
  dirty["timing"]["commit"] = "0000000-dirty";
  fails_with(dirty, "built from a working tree with uncommitted changes (0000000-dirty)");
}

// An expert of several workers cannot be trained again bit for bit, so its checkpoint is kept
// in the store's experts/ folder (committed with the records): a fine-tuning on a machine
// without the artifacts starts from that copy, and without either it is an error naming both.
TEST(SweepA3c, NonDeterministicExpertIsKeptBesideTheRecords) {
  const auto dir = testing::scratch_dir();
  json pre_cfg = committed("a3c_miniature_pretrain.json", dir);
  pre_cfg["seeds"] = {{"count", 1}, {"start", 1}};
  pre_cfg["fixed"]["config"]["workers"] = 2;
  ASSERT_EQ(run(pre_cfg).executed, 1);
  json fine_cfg = committed("a3c_miniature_finetune.json", dir);
  fine_cfg["grid"]["expert"][1]["params"]["config"]["workers"] = 2;
  const SweepConfig fine = parse_sweep_config(fine_cfg, "t");
  const auto runs = expand(fine);
  const SweepRun& expert_run = runs[3];  // the first expert run, seed 1
  ASSERT_EQ(expert_run.seed, 1u);
  const std::string id = a3c_expert_run_id(expert_run.params, 1);
  const json rec = read_json_file((dir / "pretrain" / "runs" / (id + ".json")).string());
  EXPECT_FALSE(rec.at("deterministic").get<bool>());
  EXPECT_EQ(rec.at("metrics").at("kept_checkpoint"), "experts/" + id + ".ckpt");
  const fs::path kept = dir / "pretrain" / "experts" / (id + ".ckpt");
  EXPECT_EQ(testing::read_file(kept),
            testing::read_file(dir / "pretrain" / "artifacts" / id / "final.ckpt"));
  EXPECT_FALSE(fs::exists(fs::path(kept.string() + ".tmp")));

  fs::remove_all(dir / "pretrain" / "artifacts");
  const RunContext ctx{1, (dir / "finetune").string(), ""};
  const json from_kept = execute_run(fine, expert_run, ctx, 0);
  ASSERT_FALSE(from_kept.contains("error")) << from_kept.dump();
  EXPECT_EQ(from_kept.at("metrics").at("expert").at("checkpoint"), kept.string());

  fs::remove(kept);
  const json lost = execute_run(fine, expert_run, ctx, 0);
  ASSERT_TRUE(lost.contains("error"));
  const std::string msg = lost.at("error");
  EXPECT_NE(msg.find(kept.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("was not deterministic, so it cannot be redone"), std::string::npos) << msg;
}

TEST(SweepA3c, BadParametersAreNamedBeforeAnythingRuns) {
  const auto dir = testing::scratch_dir();
  const json base = committed("a3c_miniature_pretrain.json", dir);
  const auto expect_key = [&](json c, const std::string& key) {
    try {
      parse_sweep_config(c, "test");
      ADD_FAILURE() << "accepted " << c["fixed"].dump();
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
    }
  };
  json c = base;
  c["fixed"]["variant"] = "xyz";
  expect_key(c, "'variant'");
  c = base;
  c["fixed"]["config"]["seed"] = 3;
  expect_key(c, "'config.seed'");
  c = base;
  c["fixed"]["config"]["env"]["maps"] = json::array({"x.csv"});
  expect_key(c, "'config.env.maps'");
  c = base;
  c["fixed"]["threshold"] = 1.5;
  expect_key(c, "'threshold'");
  c = base;
  c["fixed"]["config"]["learning_rate"] = 1e-3;
  expect_key(c, "'learning_rate'");
  c = base;
  c["fixed"]["maps"] = json::array();
  c["fixed"]["category"] = "lava";
  expect_key(c, "'category'");
  json f = committed("a3c_miniature_finetune.json", dir);
  f["grid"]["expert"][1]["stor"] = "x";
  expect_key(f, "'expert.stor'");
}

TEST(SweepA3c, CommittedFineTuningConfigsNameRunsOfTheirPreTrainingConfigs) {
  // Every expert that a committed fine-tuning sweep names is a run of its pre-training sweep
  // (same parameters and seed), and every fine-tuning seed has its expert.
  for (const auto& [pre, fine] : {std::pair{"seed003_table1.json", "seed003_table2.json"},
                                  {"seed003_table1_rerun.json", "seed003_table2_rerun.json"},
                                  {"a3c_tiny_fire_pretrain.json", "a3c_tiny_fire_finetune.json"},
                                  {"a3c_miniature_pretrain.json", "a3c_miniature_finetune.json"}}) {
    std::set<std::string> ids;
    for (const auto& r : expand(load_sweep_config(kSweeps + "/" + pre))) ids.insert(r.id);
    std::size_t experts = 0;
    for (const auto& r : expand(load_sweep_config(kSweeps + "/" + fine))) {
      const std::string id = a3c_expert_run_id(r.params, r.seed);
      if (id.empty()) continue;
      ++experts;
      EXPECT_TRUE(ids.count(id)) << fine << " run " << r.index << " names " << id
                                 << ", not a run of " << pre;
    }
    EXPECT_GT(experts, 0u) << fine;
  }
}

#ifdef SHOAL_CLI
pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stdout);
    std::freopen("/dev/null", "w", stderr);
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  return pid;
}

int wait_exit_code(pid_t pid) {
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

// Output and exit status of a shell command line.
std::pair<std::string, int> capture(const std::string& command) {
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  std::string out;
  char buf[4096];
  while (const std::size_t n = std::fread(buf, 1, sizeof buf, pipe)) out.append(buf, n);
  const int status = ::pclose(pipe);
  return {out, WIFEXITED(status) ? WEXITSTATUS(status) : -1};
}

// `shoal a3c eval` on an expert's checkpoint, with the pre-training's evaluation episodes and
// seeds (3e9 + sweep seed), gives the record's pretrain_success; a file that is not a checkpoint
// is an error naming it.
TEST(SweepA3c, EvalCommandGivesTheRecordedEvaluation) {
  const auto dir = testing::scratch_dir();
  json c = committed("a3c_miniature_pretrain.json", dir);
  c["seeds"] = json::array({2});
  ASSERT_EQ(run(c).executed, 1);
  const std::string id = expand(parse_sweep_config(c, "test"))[0].id;
  const json record = read_json_file((dir / "pretrain" / "runs" / (id + ".json")).string());
  const std::string ckpt = (dir / "pretrain" / "artifacts" / id / "final.ckpt").string();
  const auto [out, code] =
      capture(std::string(SHOAL_CLI) + " a3c eval " + ckpt + " --episodes 50 --seed 3000000002");
  ASSERT_EQ(code, 0) << out;
  char want[64];
  std::snprintf(want, sizeof want, "episodes won (%.3f)",
                record.at("metrics").at("pretrain_success").get<double>());
  EXPECT_NE(out.find(want), std::string::npos) << out << " wanted " << want;
  EXPECT_NE(out.find("action_repeat 1, max_episode_steps 500"), std::string::npos) << out;
  // --config changes the protocol (here the cap): the episodes are then capped there.
  const auto [capped, code2] = capture(std::string(SHOAL_CLI) + " a3c eval " + ckpt +
                                       " --episodes 50 --config '{\"eval_max_episode_steps\": 1}'");
  ASSERT_EQ(code2, 0) << capped;
  EXPECT_NE(capped.find("mean length 1.0 actions"), std::string::npos) << capped;
  // --heatmap draws the checkpoint's action probabilities as the sweep reports draw them.
  const fs::path png = dir / "heat.png", want_png = dir / "want.png";
  const auto [drawn, code3] = capture(std::string(SHOAL_CLI) + " a3c eval " + ckpt +
                                      " --episodes 1 --heatmap " + png.string());
  ASSERT_EQ(code3, 0) << drawn;
  const a3c::A3cConfig cfg = a3c::parse_a3c_config(nn::load_checkpoint(ckpt).meta.at("config"));
  a3c::write_heat_map_png(want_png.string(),
                          a3c::action_heat_map(cfg, a3c::load_params(ckpt, cfg)));
  EXPECT_EQ(read_text_file(png.string()), read_text_file(want_png.string()));

  const fs::path bad = dir / "not_a_checkpoint.ckpt";
  std::ofstream(bad) << "hello";
  const auto [err, bad_code] = capture(std::string(SHOAL_CLI) + " a3c eval " + bad.string());
  EXPECT_NE(bad_code, 0);
  EXPECT_NE(err.find(bad.string()), std::string::npos) << err;
}

#ifdef SHOAL_MPIEXEC
// Under mpirun without --out, every rank writes its runs' artifacts into the config's own
// folder (the other ranks once took the folder from a config they had not parsed yet, and wrote
// into sweep_out/ below the working directory).
TEST(SweepA3c, MpiRanksWriteArtifactsIntoTheConfigsFolder) {
  const auto dir = testing::scratch_dir();
  json c = committed("a3c_miniature_pretrain.json", dir);
  c["seeds"] = {{"count", 4}, {"start", 1}};
  c["out"] = (dir / "mpi").string();
  const fs::path config = dir / "mpi.json";
  std::ofstream(config) << c.dump(2);
  const fs::path cwd = fs::current_path();
  fs::create_directories(dir / "cwd");
  fs::current_path(dir / "cwd");
  const int code =
      wait_exit_code(spawn({SHOAL_MPIEXEC, "-np", "2", "--oversubscribe", "--allow-run-as-root",
                            SHOAL_CLI, "sweep", config.string(), "--quiet"}));
  fs::current_path(cwd);
  ASSERT_EQ(code, 0);
  std::set<int> ranks;
  for (const auto& r : expand(parse_sweep_config(c, "test"))) {
    const json record = read_json_file((dir / "mpi" / "runs" / (r.id + ".json")).string());
    ranks.insert(record.at("timing").at("rank").get<int>());
    EXPECT_TRUE(fs::exists(dir / "mpi" / "artifacts" / r.id / "final.ckpt")) << r.id;
    EXPECT_TRUE(fs::exists(dir / "mpi" / "logs" / (r.id + ".jsonl"))) << r.id;
  }
  EXPECT_EQ(ranks, (std::set<int>{0, 1}));
  EXPECT_FALSE(fs::exists(dir / "cwd" / "sweep_out"));
}
#endif

TEST(SweepA3c, KilledRunResumesFromItsCheckpointWithTheSameMetrics) {
  const auto dir = testing::scratch_dir();
  json c = committed("a3c_miniature_pretrain.json", dir);
  c["seeds"] = json::array({7});
  c["fixed"]["steps"] = 24000;
  c["fixed"]["curve_points"] = 24;
  c["fixed"]["checkpoint_every"] = 2000;
  const fs::path config = dir / "resume.json";
  std::ofstream(config) << c.dump(2);
  const std::string id = expand(parse_sweep_config(c, "test"))[0].id;
  const auto args = [&](const fs::path& out) {
    return std::vector<std::string>{SHOAL_CLI, "sweep",      config.string(),
                                    "--out",   out.string(), "--quiet"};
  };
  ASSERT_EQ(wait_exit_code(spawn(args(dir / "ref"))), 0);

  // Killed once its first checkpoint is on disk (the file appears by rename: complete).
  const fs::path ckpt = dir / "killed" / "artifacts" / id / "resume.ckpt";
  const pid_t pid = spawn(args(dir / "killed"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(ckpt) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  ::kill(pid, SIGKILL);
  ASSERT_EQ(wait_exit_code(pid), 128 + SIGKILL) << "the sweep ended before it was killed";
  ASSERT_TRUE(fs::exists(ckpt));
  ASSERT_EQ(testing::count_record_files(dir / "killed"), 0u);
  ASSERT_EQ(wait_exit_code(spawn(args(dir / "killed"))), 0);

  const json ref = read_json_file((dir / "ref" / "runs" / (id + ".json")).string());
  const json got = read_json_file((dir / "killed" / "runs" / (id + ".json")).string());
  EXPECT_TRUE(got.at("timing").at("resumed").get<bool>());
  EXPECT_FALSE(ref.at("timing").at("resumed").get<bool>());
  testing::expect_deterministic_run(got);
  EXPECT_EQ(got.at("metrics"), ref.at("metrics"));
  EXPECT_FALSE(fs::exists(ckpt)) << "a finished run removes its resume checkpoint";
}
#endif

}  // namespace
}  // namespace shoal::sweep
