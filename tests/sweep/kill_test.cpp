// The real `shoal sweep` binary, killed with SIGKILL mid-way and rerun, must end with every run
// recorded exactly once and the same records as an uninterrupted sweep (timings apart). With
// SHOAL_WITH_MPI, `mpirun -np 2` must give the same records as one process.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "sweep/grid.h"
#include "sweep_test_util.h"
#include "worldmodel_sweep_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// 16 rollout runs of a few tens of milliseconds each, one engine thread.
fs::path write_config(const fs::path& dir) {
  const json c = {{"name", "kill"},
                  {"runner", "rollout"},
                  {"grid", {{"env", {"FishMaze-v0", "CartPole-v1"}}, {"num_envs", {512, 1024}}}},
                  {"fixed", {{"steps", 2000}}},
                  {"seeds", {{"count", 4}}},
                  {"num_threads", 1}};
  const fs::path path = dir / "kill.json";
  std::ofstream(path) << c.dump(2);
  return path;
}

pid_t spawn(const std::vector<std::string>& args) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    // Quiet child: its output would interleave with the test log.
    std::freopen("/dev/null", "w", stdout);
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

std::vector<std::string> sweep_args(const fs::path& config, const fs::path& out) {
  return {SHOAL_CLI, "sweep", config.string(), "--out", out.string(), "--quiet"};
}

// Every run of the config appears once, in run order, with the reference's records.
void expect_same_records(const fs::path& config, const fs::path& out,
                         const std::vector<json>& reference) {
  const auto runs = expand(load_sweep_config(config.string()));
  const auto records = testing::records_without_timing(out);
  ASSERT_EQ(records.size(), runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) EXPECT_EQ(records[i]["id"], runs[i].id) << i;
  EXPECT_EQ(records, reference);
  EXPECT_EQ(testing::count_record_files(out), runs.size());
}

TEST(SweepKill, SigkillMidwayThenRerunCompletesExactlyOnce) {
  const auto dir = testing::scratch_dir();
  const auto config = write_config(dir);
  ASSERT_EQ(wait_exit_code(spawn(sweep_args(config, dir / "ref"))), 0);
  const auto reference = testing::records_without_timing(dir / "ref");
  ASSERT_EQ(reference.size(), 16u);

  // Kill as soon as a few records exist, twice, then let it finish.
  for (std::size_t kill_after : {3u, 9u}) {
    const pid_t pid = spawn(sweep_args(config, dir / "killed"));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    while (testing::count_record_files(dir / "killed") < kill_after &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ::kill(pid, SIGKILL);
    EXPECT_EQ(wait_exit_code(pid), 128 + SIGKILL) << "the sweep ended before it was killed";
    const std::size_t stored = testing::count_record_files(dir / "killed");
    EXPECT_GE(stored, kill_after);
    EXPECT_LT(stored, 16u) << "nothing was left to resume";
  }
  ASSERT_EQ(wait_exit_code(spawn(sweep_args(config, dir / "killed"))), 0);
  expect_same_records(config, dir / "killed", reference);
  for (const auto& e : fs::directory_iterator(dir / "killed" / "runs"))
    EXPECT_EQ(e.path().extension(), ".json") << e.path();
}

// The same with the worldmodel kind: 8 tiny train + evaluate runs on the glyph data set.
TEST(SweepKill, WorldModelSweepResumesWithoutLosingOrDuplicatingACell) {
  const auto dir = testing::scratch_dir();
  const json c = {{"name", "wm_kill"},
                  {"runner", "worldmodel"},
                  {"grid", {{"game", {"linear", "complex"}}, {"h_max", {1, 2}}}},
                  {"fixed", testing::tiny_worldmodel_params(testing::write_glyph_data(dir))},
                  {"seeds", {1, 2}},
                  {"num_threads", 1}};
  const fs::path config = dir / "wm_kill.json";
  std::ofstream(config) << c.dump(2);
  ASSERT_EQ(wait_exit_code(spawn(sweep_args(config, dir / "ref"))), 0);
  const auto reference = testing::records_without_timing(dir / "ref");
  ASSERT_EQ(reference.size(), 8u);

  for (std::size_t kill_after : {2u, 5u}) {
    const pid_t pid = spawn(sweep_args(config, dir / "killed"));
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (testing::count_record_files(dir / "killed") < kill_after &&
           std::chrono::steady_clock::now() < deadline)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ::kill(pid, SIGKILL);
    EXPECT_EQ(wait_exit_code(pid), 128 + SIGKILL) << "the sweep ended before it was killed";
    const std::size_t stored = testing::count_record_files(dir / "killed");
    EXPECT_GE(stored, kill_after);
    EXPECT_LT(stored, 8u) << "nothing was left to resume";
  }
  ASSERT_EQ(wait_exit_code(spawn(sweep_args(config, dir / "killed"))), 0);
  expect_same_records(config, dir / "killed", reference);
  // The table has every cell once, from 2 seeds each.
  std::ifstream in(dir / "killed" / "success.csv");
  std::vector<std::string> rows;
  for (std::string line; std::getline(in, line);) rows.push_back(line);
  ASSERT_EQ(rows.size(), 5u);
  for (std::size_t i = 1; i < rows.size(); ++i)
    EXPECT_EQ(rows[i].substr(rows[i].size() - 2), ",2") << rows[i];
}

// A world-model run killed after it wrote a resume file continues from it on the rerun and
// stores the record an uninterrupted run stores.
TEST(SweepKill, WorldModelRunKilledMidwayResumesToTheSameRecord) {
  const auto dir = testing::scratch_dir();
  json fixed = testing::tiny_worldmodel_params(testing::write_glyph_data(dir));
  fixed["samples"] = 6400;  // 100 rounds of 64: resume files after rounds 10, 20, ...
  fixed["learner"]["round_subsequences"] = 64;
  const json c = {{"name", "wm_resume"}, {"runner", "worldmodel"}, {"grid", json::object()},
                  {"fixed", fixed},      {"seeds", {3}},           {"num_threads", 1}};
  const fs::path config = dir / "wm_resume.json";
  std::ofstream(config) << c.dump(2);
  ASSERT_EQ(wait_exit_code(spawn(sweep_args(config, dir / "ref"))), 0);
  const auto reference = testing::records_without_timing(dir / "ref");
  ASSERT_EQ(reference.size(), 1u);

  const std::string id = expand(load_sweep_config(config.string()))[0].id;
  const fs::path resume = dir / "killed" / "artifacts" / id / "resume.ckpt";
  const pid_t pid = spawn(sweep_args(config, dir / "killed"));
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (!fs::exists(resume) && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::kill(pid, SIGKILL);
  EXPECT_EQ(wait_exit_code(pid), 128 + SIGKILL) << "the run ended before it was killed";
  ASSERT_TRUE(fs::exists(resume));
  EXPECT_EQ(testing::count_record_files(dir / "killed"), 0u);

  ASSERT_EQ(wait_exit_code(spawn(sweep_args(config, dir / "killed"))), 0);
  expect_same_records(config, dir / "killed", reference);
  const json record = read_json_file((dir / "killed" / "runs" / (id + ".json")).string());
  EXPECT_TRUE(record.at("timing").at("resumed").get<bool>());
  EXPECT_FALSE(fs::exists(resume)) << "the resume file outlived its record";
}

#ifdef SHOAL_MPIEXEC
TEST(SweepMpi, TwoRanksGiveTheRecordsOfOne) {
  const auto dir = testing::scratch_dir();
  const auto config = write_config(dir);
  ASSERT_EQ(wait_exit_code(spawn(sweep_args(config, dir / "one"))), 0);
  std::vector<std::string> args = {SHOAL_MPIEXEC, "-np", "2", "--oversubscribe",
                                   "--allow-run-as-root"};
  for (const auto& a : sweep_args(config, dir / "two")) args.push_back(a);
  ASSERT_EQ(wait_exit_code(spawn(args)), 0);
  expect_same_records(config, dir / "two", testing::records_without_timing(dir / "one"));
  // Both ranks executed runs (the queue hands them to whoever asks).
  std::set<int> ranks;
  std::ifstream in(dir / "two" / "results.jsonl");
  for (std::string line; std::getline(in, line);)
    ranks.insert(json::parse(line)["timing"]["rank"].get<int>());
  EXPECT_EQ(ranks, (std::set<int>{0, 1}));
}
#endif

}  // namespace
}  // namespace shoal::sweep
