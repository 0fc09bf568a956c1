// The rule that keeps the records of an unrebuildable build (a dirty tree, or no git) from being
// marked deterministic (sweep/build_id.h, docs/sweeps.md "Records of a dirty build"). The rule is
// a function of the commit string, so it is tested on strings, not on the state of this checkout.
#include "sweep/build_id.h"

#include <gtest/gtest.h>

#include "sweep/grid.h"
#include "sweep/sweep.h"
#include "sweep_test_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;

TEST(SweepBuildId, OnlyACleanCommitCanBeRebuilt) {
  EXPECT_EQ(unrebuildable_reason("e19df27"), "");
  EXPECT_EQ(unrebuildable_reason("v0.1.0-3-ge19df27"), "");
  const std::string dirty = unrebuildable_reason("e19df27-dirty");
  EXPECT_NE(dirty.find("uncommitted changes (e19df27-dirty)"), std::string::npos) << dirty;
  for (const char* unknown : {"unknown", ""}) {
    const std::string why = unrebuildable_reason(unknown);
    EXPECT_NE(why.find("commit is unknown"), std::string::npos) << unknown << ": " << why;
  }
  // "dirty" alone is a (strange) tag name, not the suffix.
  EXPECT_EQ(unrebuildable_reason("dirty"), "");
}

TEST(SweepBuildId, ACleanBuildMarksRecordsAsBefore) {
  json nondet_kind;
  mark_determinism(nondet_kind, false, true, "e19df27");
  EXPECT_EQ(nondet_kind, json({{"deterministic", true}}));
  json hogwild;
  mark_determinism(hogwild, false, false, "e19df27");
  EXPECT_EQ(hogwild, json({{"deterministic", false}}));
  // A deterministic kind's records carry no field: the kind's contract is the mark.
  json det_kind = json::object();
  mark_determinism(det_kind, true, true, "e19df27");
  EXPECT_EQ(det_kind, json::object());
}

TEST(SweepBuildId, ADirtyBuildMarksNoRecordDeterministic) {
  for (const bool kind_deterministic : {true, false})
    for (const bool run_deterministic : {true, false}) {
      json r = json::object();
      mark_determinism(r, kind_deterministic, run_deterministic, "e19df27-dirty");
      EXPECT_FALSE(r.at("deterministic").get<bool>()) << r.dump();
      EXPECT_EQ(r.at("run_deterministic").get<bool>(), run_deterministic) << r.dump();
      EXPECT_EQ(r.at("unrebuildable"), unrebuildable_reason("e19df27-dirty"));
    }
  json unknown = json::object();
  mark_determinism(unknown, true, true, "unknown");
  EXPECT_FALSE(unknown.at("deterministic").get<bool>());
  EXPECT_NE(unknown.at("unrebuildable").get<std::string>().find("unknown"), std::string::npos);
}

json record(const json& fields, const std::string& commit) {
  json r = fields;
  r["timing"] = {{"commit", commit}};
  return r;
}

TEST(SweepBuildId, OnlyTheSameBinaryRedoesARecordOfADirtyBuild) {
  // A clean deterministic record: any build may try (the parameters' hash then decides).
  const json clean = record({{"deterministic", true}}, "c7e5926");
  EXPECT_TRUE(redoable_by(clean, "e19df27"));
  EXPECT_TRUE(redoable_by(clean, "e19df27-dirty"));
  EXPECT_EQ(not_redoable_reason(clean, "e19df27"), "");
  // A Hogwild run: nobody.
  const json hogwild = record({{"deterministic", false}}, "c7e5926");
  EXPECT_FALSE(redoable_by(hogwild, "c7e5926"));
  EXPECT_EQ(not_redoable_reason(hogwild, "c7e5926"), "its run was not deterministic");
  // This rule's mark of a dirty build: only a build of the same description.
  json marked = record(json::object(), "76d3535-dirty");
  mark_determinism(marked, false, true, "76d3535-dirty");
  EXPECT_TRUE(redoable_by(marked, "76d3535-dirty"));
  EXPECT_FALSE(redoable_by(marked, "76d3535"));
  // A record of a dirty build written before the rule says "deterministic": true.
  const json old = record({{"deterministic", true}}, "76d3535-dirty");
  EXPECT_FALSE(redoable_by(old, "e19df27"));
  const std::string why = not_redoable_reason(old, "e19df27");
  EXPECT_NE(why.find("uncommitted changes (76d3535-dirty)"), std::string::npos) << why;
  EXPECT_NE(why.find("this build is another (e19df27)"), std::string::npos) << why;
  // No commit at all (a record older than timing.commit) counts as unknown.
  EXPECT_FALSE(redoable_by(json({{"deterministic", true}}), "e19df27"));
  // A record of a dirty build whose run was Hogwild: not even the same binary.
  json dirty_hogwild = json::object();
  mark_determinism(dirty_hogwild, false, false, "76d3535-dirty");
  dirty_hogwild["timing"] = {{"commit", "76d3535-dirty"}};
  EXPECT_FALSE(redoable_by(dirty_hogwild, "76d3535-dirty"));
}

// execute_run applies the rule with this binary's commit to every kind's record.
TEST(SweepBuildId, EveryRecordNamesItsBuildAndFollowsTheRule) {
  testing::register_test_runner();
  const SweepConfig c = parse_sweep_config(
      {{"name", "b"}, {"runner", "test_poly"}, {"seeds", {{"count", 1}}}, {"out", "unused"}},
      "build_id.json");
  const json r = execute_run(c, expand(c).at(0), RunContext{}, 0);
  ASSERT_FALSE(r.contains("error")) << r.dump();
  EXPECT_EQ(r.at("timing").at("commit"), build_commit());
  EXPECT_FALSE(build_commit().empty());
  json expected = json::object();
  mark_determinism(expected, true, true, build_commit());
  json got = json::object();
  for (const char* key : {"deterministic", "run_deterministic", "unrebuildable"})
    if (r.contains(key)) got[key] = r.at(key);
  EXPECT_EQ(got, expected) << r.dump();
}

}  // namespace
}  // namespace shoal::sweep
