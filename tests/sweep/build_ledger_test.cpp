// The ledger of builds that started a run (sweep/build_ledger.h), and what execute_run makes of
// it: a record of a run that another build started says which builds trained it and is not
// marked deterministic; a run one build trained leaves no ledger and no empty folder behind.
#include "sweep/build_ledger.h"

#include <gtest/gtest.h>

#include <fstream>

#include "core/error.h"
#include "io/text_file.h"
#include "sweep/build_id.h"
#include "sweep/grid.h"
#include "sweep/sweep.h"
#include "sweep_test_util.h"

namespace shoal::sweep {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using Builds = std::vector<std::string>;

TEST(SweepBuildLedger, ListsTheBuildsInTheOrderTheyStartedTheRun) {
  const fs::path dir = testing::scratch_dir() / "artifacts" / "run";
  EXPECT_EQ(enter_build_ledger(dir, "29a789c"), Builds({"29a789c"}));
  EXPECT_EQ(read_text_file((dir / kBuildLedgerName).string()), "29a789c\n");
  // Started again by the same build: one entry still.
  EXPECT_EQ(enter_build_ledger(dir, "29a789c"), Builds({"29a789c"}));
  EXPECT_EQ(enter_build_ledger(dir, "8d118d5"), Builds({"29a789c", "8d118d5"}));
  EXPECT_EQ(enter_build_ledger(dir, "29a789c"), Builds({"29a789c", "8d118d5", "29a789c"}));
  EXPECT_EQ(read_text_file((dir / kBuildLedgerName).string()), "29a789c\n8d118d5\n29a789c\n");
  close_build_ledger(dir, true);
  EXPECT_FALSE(fs::exists(dir));
}

TEST(SweepBuildLedger, KeepsAFolderTheRunDidNotMakeOrThatHoldsFiles) {
  const fs::path dir = testing::scratch_dir() / "run";
  enter_build_ledger(dir, "29a789c");
  close_build_ledger(dir, false);
  EXPECT_TRUE(fs::exists(dir));
  EXPECT_FALSE(fs::exists(dir / kBuildLedgerName));
  enter_build_ledger(dir, "29a789c");
  std::ofstream(dir / "final.ckpt") << "x";
  close_build_ledger(dir, true);
  EXPECT_TRUE(fs::exists(dir / "final.ckpt"));
  EXPECT_FALSE(fs::exists(dir / kBuildLedgerName));
}

TEST(SweepBuildLedger, AMalformedLedgerIsAFileErrorNamingItsLine) {
  const fs::path dir = testing::scratch_dir();
  std::ofstream(dir / kBuildLedgerName) << "29a789c\n\nnot a commit\n";
  try {
    enter_build_ledger(dir, "8d118d5");
    FAIL() << "a malformed ledger was accepted";
  } catch (const FileError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find((dir / kBuildLedgerName).string() + ":3"), std::string::npos) << what;
    EXPECT_NE(what.find("'not a commit'"), std::string::npos) << what;
  }
  // Nothing was written over.
  EXPECT_EQ(read_text_file((dir / kBuildLedgerName).string()), "29a789c\n\nnot a commit\n");
}

TEST(SweepBuildLedger, ARunResumedByAnotherBuildIsNotDeterministic) {
  json one = json::object();
  mark_determinism(one, true, true, "8d118d5", {"8d118d5"});
  EXPECT_EQ(one, json::object());
  for (const bool kind_deterministic : {true, false}) {
    json r = json::object();
    mark_determinism(r, kind_deterministic, true, "8d118d5", {"29a789c", "8d118d5"});
    EXPECT_FALSE(r.at("deterministic").get<bool>()) << r.dump();
    EXPECT_TRUE(r.at("run_deterministic").get<bool>()) << r.dump();
    EXPECT_EQ(r.at("unrebuildable"), several_builds_reason({"29a789c", "8d118d5"}));
  }
  const std::string why = several_builds_reason({"29a789c", "8d118d5", "29a789c"});
  EXPECT_NE(why.find("trained by 29a789c, then 8d118d5 and then 29a789c"), std::string::npos)
      << why;
  // A dirty build's reason comes first: it is the one that holds whatever else is true.
  json dirty = json::object();
  mark_determinism(dirty, true, true, "8d118d5-dirty", {"29a789c", "8d118d5-dirty"});
  EXPECT_EQ(dirty.at("unrebuildable"), unrebuildable_reason("8d118d5-dirty"));
}

TEST(SweepBuildLedger, ExecuteRunRecordsTheBuildsAndCleansUp) {
  testing::register_test_runner();
  const fs::path out = testing::scratch_dir();
  const SweepConfig c = parse_sweep_config(
      {{"name", "b"}, {"runner", "test_poly"}, {"seeds", {{"count", 2}}}, {"out", out.string()}},
      "ledger.json");
  const auto runs = expand(c);
  RunContext ctx;
  ctx.out_dir = out.string();
  // One build from start to end: the record is as without a ledger, which is gone with its folder.
  const json plain = execute_run(c, runs.at(0), ctx, 0);
  ASSERT_FALSE(plain.contains("error")) << plain.dump();
  EXPECT_FALSE(plain.at("timing").contains("builds")) << plain.dump();
  EXPECT_EQ(plain.at("timing").at("commit"), build_commit());
  EXPECT_FALSE(fs::exists(out / "artifacts" / runs.at(0).id));
  // Started earlier by another build (its ledger is what a killed run leaves behind).
  const fs::path dir = out / "artifacts" / runs.at(1).id;
  enter_build_ledger(dir, "0badc0de");
  const json resumed = execute_run(c, runs.at(1), ctx, 0);
  ASSERT_FALSE(resumed.contains("error")) << resumed.dump();
  EXPECT_EQ(resumed.at("timing").at("builds"), json({"0badc0de", build_commit()}));
  EXPECT_EQ(resumed.at("metrics"), execute_run(c, runs.at(1), RunContext{}, 0).at("metrics"));
  EXPECT_FALSE(resumed.at("deterministic").get<bool>()) << resumed.dump();
  // (On a dirty build the dirty tree is the reason given.)
  if (unrebuildable_reason(build_commit()).empty()) {
    EXPECT_NE(resumed.at("unrebuildable").get<std::string>().find("0badc0de"), std::string::npos);
  }
  EXPECT_TRUE(fs::exists(dir));  // the run did not make it
  EXPECT_FALSE(fs::exists(dir / kBuildLedgerName));
}

TEST(SweepBuildLedger, AFailedRunKeepsItsLedger) {
  testing::register_test_runner();
  const fs::path out = testing::scratch_dir();
  const SweepConfig c = parse_sweep_config({{"name", "b"},
                                            {"runner", "test_poly"},
                                            {"fixed", {{"b", -1}}},
                                            {"seeds", {{"count", 1}}},
                                            {"out", out.string()}},
                                           "ledger.json");
  RunContext ctx;
  ctx.out_dir = out.string();
  const auto run = expand(c).at(0);
  const json r = execute_run(c, run, ctx, 0);
  EXPECT_TRUE(r.contains("error")) << r.dump();
  EXPECT_EQ(read_text_file((out / "artifacts" / run.id / kBuildLedgerName).string()),
            build_commit() + "\n");
}

}  // namespace
}  // namespace shoal::sweep
