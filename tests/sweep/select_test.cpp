// `shoal sweep --only`: which runs a filter keeps, that a partial run stores the same records a
// whole run would (so the rest resumes), and filters that are typos named in the error.
#include "sweep/select.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "sweep/runner.h"
#include "sweep/store.h"
#include "sweep/sweep.h"
#include "sweep_test_util.h"
#include "test_util.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;
using shoal::testing::error_message;

std::vector<SweepRun> runs_of(const std::string& text) {
  testing::register_test_runner();
  return expand(parse_sweep_config(json::parse(text), "t.json"));
}

// grid a: 0.5, 2.0; b: 1, 2, 3; seeds 7, 8, 9 -> 18 runs; "o" is an object-valued fixed key.
const char* const kConfig = R"({"name": "t", "runner": "test_poly",
    "grid": {"b": [1, 2, 3], "a": [0.5, 2.0]}, "seeds": [7, 8, 9]})";

std::vector<std::string> described(const std::vector<SweepRun>& runs) {
  std::vector<std::string> out;
  for (const auto& r : runs)
    out.push_back(r.params.at("a").dump() + "/" + r.params.at("b").dump() + "/" +
                  std::to_string(r.seed));
  return out;
}

TEST(SweepSelect, KeysAreAndedAlternativesOfOneKeyOred) {
  const auto all = runs_of(kConfig);
  ASSERT_EQ(all.size(), 18u);
  EXPECT_EQ(select_runs(all, {}).size(), 18u);
  EXPECT_EQ(described(select_runs(all, {"a=2.0", "b=3"})),
            (std::vector<std::string>{"2.0/3/7", "2.0/3/8", "2.0/3/9"}));
  EXPECT_EQ(described(select_runs(all, {"b=1", "b=3", "seed=9", "a=0.5"})),
            (std::vector<std::string>{"0.5/1/9", "0.5/3/9"}));
  EXPECT_EQ(described(select_runs(all, {"seed=8-9", "a=0.5", "b=2"})),
            (std::vector<std::string>{"0.5/2/8", "0.5/2/9"}));
  // Selected runs keep their ids and indices: they are the whole sweep's runs.
  const auto some = select_runs(all, {"b=2"});
  for (const auto& r : some) {
    EXPECT_EQ(r.id, all[r.index].id);
    EXPECT_EQ(r.params, all[r.index].params);
  }
}

// A kind with a string and an object parameter, as the A3C kinds' "preset" and "expert".
void register_select_runner() {
  static const bool done = [] {
    RunnerKind k;
    k.description = "test: parameters of every JSON kind";
    k.defaults = {{"x", 1}, {"label", "x"}, {"e", json::object()}};
    k.run = [](const json& p, uint64_t, const RunContext&) {
      RunOutput out;
      out.metrics["x"] = p["x"];
      return out;
    };
    register_runner("test_select", k);
    return true;
  }();
  (void)done;
}

TEST(SweepSelect, ValuesAreJsonOrPlainStringsAndPathsGoIntoObjects) {
  register_select_runner();
  const auto all = runs_of(R"({"name": "t", "runner": "test_select",
    "grid": {"x": [1, 2], "label": ["p,q", "r"],
             "e": [{}, {"arm": "RPP", "n": 3}, {"arm": "FM", "n": 3}]},
    "seeds": [1]})");
  ASSERT_EQ(all.size(), 12u);
  EXPECT_EQ(select_runs(all, {"label=p,q"}).size(), 6u);    // not JSON: a string
  EXPECT_EQ(select_runs(all, {"label=\"r\""}).size(), 6u);  // JSON string
  EXPECT_EQ(select_runs(all, {"e={}"}).size(), 4u);         // JSON object
  EXPECT_EQ(select_runs(all, {"e.arm=RPP"}).size(), 4u);    // a dotted path
  EXPECT_EQ(select_runs(all, {"e.arm=RPP", "e.arm=FM"}).size(), 8u);
  EXPECT_EQ(select_runs(all, {"e.n=3", "x=2"}).size(), 4u);  // a number at a path
  for (const auto& r : select_runs(all, {"e={}"})) EXPECT_TRUE(r.params.at("e").empty());
}

TEST(SweepSelect, TyposAndEmptySelectionsAreNamed) {
  const auto all = runs_of(kConfig);
  for (const auto& item : std::vector<std::pair<std::string, std::string>>{
           {"b", "'b': expected KEY=VALUE"},
           {"=3", "'=3': expected KEY=VALUE"},
           {"b=4", "'b=4': matches no run"},
           {"bb=1", "'bb=1': matches no run"},
           {"b.c=1", "'b.c=1': matches no run"},
           {"seed=10-12", "'seed=10-12': matches no run"},
           {"seed=9-7", "seed range 9-7 is empty"},
           {"seed=x", "seed 'x' must be a non-negative integer"},
           {"seed=-3", "seed '' must be a non-negative integer"}}) {
    // Named copies: clang before 16 cannot capture a structured binding in a lambda.
    const std::string& filter = item.first;
    const std::string& want = item.second;
    const auto msg = error_message<ConfigError>([&] { select_runs(all, {filter}); });
    EXPECT_NE(msg.find(want), std::string::npos) << filter << ": " << msg;
  }
  // Each filter matches something, together nothing.
  const auto msg = error_message<ConfigError>([&] {
    select_runs(all, {"a=0.5", "seed=7", "a=9"});
  });
  EXPECT_NE(msg.find("'a=9': matches no run"), std::string::npos) << msg;
}

TEST(SweepSelect, PartialSweepsStoreTheWholeSweepsRecords) {
  testing::register_test_runner();
  const SweepConfig c = parse_sweep_config(json::parse(kConfig), "t.json");
  const auto whole_dir = testing::scratch_dir() / "whole",
             part_dir = testing::scratch_dir() / "part";
  SweepOptions o;
  o.progress = false;
  o.out = whole_dir.string();
  EXPECT_EQ(run_sweep(c, o).executed, 18);
  o.out = part_dir.string();
  o.only = {"b=2", "seed=7-8"};
  const SweepReport first = run_sweep(c, o);
  EXPECT_EQ(first.total, 4);
  EXPECT_EQ(first.executed, 4);
  EXPECT_EQ(ResultStore(o.out).load().size(), 4u);
  // The rest of the sweep resumes: only the other 14 run, and the records are the whole run's.
  o.only.clear();
  const SweepReport rest = run_sweep(c, o);
  EXPECT_EQ(rest.skipped, 4);
  EXPECT_EQ(rest.executed, 14);
  const auto whole = ResultStore(whole_dir.string()).load();
  const auto part = ResultStore(part_dir.string()).load();
  ASSERT_EQ(part.size(), whole.size());
  for (const auto& [id, record] : whole) EXPECT_EQ(part.at(id).at("metrics"), record.at("metrics"));
}

}  // namespace
}  // namespace shoal::sweep
