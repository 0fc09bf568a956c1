#include "learners/a3c/report.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "core/error.h"
#include "io/svg_plot.h"
#include "io/text_file.h"
#include "learners/a3c/evaluate.h"
#include "learners/a3c/experiment.h"
#include "learners/a3c/rank_tests.h"
#include "learners/a3c/stats.h"

namespace shoal::a3c {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// Records grouped by observation setup (the preset) and arm, both in order of appearance.
struct Group {
  std::string setup, arm;
  std::vector<json> records;
};
std::vector<Group> group_records(const std::vector<json>& records) {
  std::vector<Group> groups;
  for (const auto& r : records) {
    const json& m = r.at("metrics");
    const std::string setup = m.at("setup"), arm = m.at("arm");
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const Group& g) { return g.setup == setup && g.arm == arm; });
    if (it == groups.end()) it = groups.insert(groups.end(), Group{setup, arm, {}});
    it->records.push_back(r);
  }
  return groups;
}

// A run's steps to the threshold as a censored value (censored at its cap).
CensoredValue steps_of(const json& r) {
  const json& m = r.at("metrics");
  if (m.at("converged").get<bool>()) return {m.at("steps_to_threshold").get<double>(), false};
  return {m.at("censored_at").get<double>(), true};
}

json steps_json(const CensoredValue& v) {
  if (v.censored) return {{"censored_at", static_cast<std::int64_t>(v.value)}};
  return static_cast<std::int64_t>(v.value);
}

std::string file_tag(std::string s) {
  for (char& c : s)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return s;
}

// Per-arm statistics of steps to the threshold. Mean, std, t interval and Welch treat a censored
// run as if it converged at its cap, so they are flagged (`censored_counted_at_cap`); the rank
// statistics are exact with censoring at a common cap, which ranks above every converged run.
json arm_summary(const std::vector<CensoredValue>& v) {
  std::vector<double> x;
  std::int64_t censored = 0;
  for (const auto& c : v) {
    x.push_back(c.value);
    censored += c.censored;
  }
  const Summary s = summarize(x);
  const Quartiles q = quartiles(x);
  const auto km = kaplan_meier_median(v);
  const MedianInterval mi = median_interval(x);
  return {{"n", s.n},
          {"converged", s.n - censored},
          {"censored", censored},
          {"mean", s.mean},
          {"std", s.std},
          {"ci95", {s.ci_low(), s.ci_high()}},
          {"censored_counted_at_cap", censored > 0},
          {"median", q.median},
          {"q1", q.q1},
          {"q3", q.q3},
          {"median_ci", {mi.low, mi.high}},
          {"median_ci_coverage", mi.coverage},
          {"km_median", km ? json(*km) : json(nullptr)}};
}

json comparison(const std::vector<CensoredValue>& base, const std::vector<CensoredValue>& arm) {
  std::vector<double> b, a;
  for (const auto& c : base) b.push_back(c.value);
  for (const auto& c : arm) a.push_back(c.value);
  json j;
  if (b.size() >= 2 && a.size() >= 2) {
    const auto w = welch_t_test(b, a);
    j["welch_baseline_minus_arm"] = {{"t", w.t},
                                     {"df", w.df},
                                     {"p", w.p_two_sided},
                                     {"diff", w.diff},
                                     {"ci95", {w.ci_low, w.ci_high}}};
  }
  const auto mw = mann_whitney_u(b, a);
  j["mann_whitney"] = {
      {"u_baseline", mw.u}, {"z", mw.z}, {"p", mw.p_two_sided}, {"exact", mw.exact}};
  const auto g = gehan_test(base, arm);
  j["gehan"] = {{"w_baseline", g.w}, {"variance", g.variance}, {"z", g.z}, {"p", g.p_two_sided}};
  return j;
}

json run_row(const json& r) {
  const json& m = r.at("metrics");
  json row = {{"id", r.at("id")},
              {"seed", r.at("seed")},
              {"steps_to_threshold", steps_json(steps_of(r))},
              {"config", m.at("config")},
              {"commit", r.at("timing").value("commit", "unknown")},
              {"deterministic", r.value("deterministic", true)}};
  for (const char* key : {"target", "maps", "pretrain_success", "eval_success", "expert"})
    if (m.contains(key)) row[key] = m[key];
  return row;
}

// A CSV number; empty where the value is undefined (NaN, or null in JSON).
std::string num(double v) {
  if (std::isnan(v)) return "";
  std::ostringstream o;
  o.precision(6);
  o << v;
  return o.str();
}

std::string per_seed(const std::vector<CensoredValue>& v) {
  std::string s;
  for (const auto& c : v)
    s += (s.empty() ? "" : ";") + (c.censored ? ">" : std::string()) +
         std::to_string(static_cast<std::int64_t>(c.value));
  return s;
}

// One SVG per setup and arm: every seed's running success against agent steps.
std::string write_curves(const std::string& dir, const std::string& what, const Group& g) {
  static const char* const kColors[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd",
                                        "#8c564b", "#e377c2", "#7f7f7f", "#bcbd22", "#17becf"};
  LinePlot plot;
  plot.title = what + ": " + g.arm + " (" + g.setup + "), running success of the last episodes";
  plot.x_label = "agent steps";
  plot.y_label = "success (training window)";
  for (std::size_t k = 0; k < g.records.size(); ++k) {
    const json& c = g.records[k].at("metrics").at("curve");
    PlotSeries s;
    s.name = "seed " + std::to_string(g.records[k].at("seed").get<std::uint64_t>());
    s.x = c.at("steps").get<std::vector<double>>();
    s.y = c.at("success").get<std::vector<double>>();
    s.color = kColors[k % std::size(kColors)];
    plot.series.push_back(std::move(s));
  }
  const std::string path = (fs::path(dir) / ("curves_" + file_tag(what) + "_" + file_tag(g.setup) +
                                             "_" + file_tag(g.arm) + ".svg"))
                               .string();
  write_svg(path, plot);
  return path;
}

// <stem>.json and <stem>.csv of a table in out_dir, written atomically; returns their paths.
std::vector<std::string> write_table(const std::string& out_dir, const std::string& stem,
                                     const json& table, const std::string& csv) {
  const std::string json_path = (fs::path(out_dir) / (stem + ".json")).string();
  write_file_atomically(json_path, table.dump(2) + "\n");
  const std::string csv_path = (fs::path(out_dir) / (stem + ".csv")).string();
  write_file_atomically(csv_path, csv);
  return {json_path, csv_path};
}

}  // namespace

std::vector<std::string> write_pretrain_report(const std::string& out_dir,
                                               const std::vector<json>& records) {
  std::vector<std::string> files;
  json table = {{"what",
                 "expert pre-training on the concept maps: sampled-policy success after "
                 "the budget, and steps until the running success first reached the "
                 "threshold (censored at the budget)"},
                {"setups", json::object()}};
  std::string csv =
      "setup,arm,n,pretrain_success_mean,pretrain_success_std,pretrain_success_median,"
      "pretrain_success_min,pretrain_success_max,steps_to_threshold_per_seed,km_median\n";
  for (const Group& g : group_records(records)) {
    std::vector<double> success;
    std::vector<CensoredValue> steps;
    json runs = json::array();
    for (const auto& r : g.records) {
      success.push_back(r.at("metrics").at("pretrain_success").get<double>());
      steps.push_back(steps_of(r));
      runs.push_back(run_row(r));
    }
    const Summary s = summarize(success);
    const Quartiles q = quartiles(success);
    const auto [lo, hi] = std::minmax_element(success.begin(), success.end());
    json arm = {{"runs", runs},
                {"pretrain_success",
                 {{"mean", s.mean},
                  {"std", s.std},
                  {"median", q.median},
                  {"q1", q.q1},
                  {"q3", q.q3},
                  {"min", *lo},
                  {"max", *hi}}},
                {"steps_to_threshold", arm_summary(steps)}};
    table["setups"][g.setup][g.arm] = arm;
    const auto km = kaplan_meier_median(steps);
    csv += g.setup + "," + g.arm + "," + std::to_string(s.n) + "," + num(s.mean) + "," +
           num(s.std) + "," + num(q.median) + "," + num(*lo) + "," + num(*hi) + "," +
           per_seed(steps) + "," + (km ? num(*km) : "not reached") + "\n";
    files.push_back(write_curves(out_dir, "pretrain", g));
  }
  const auto tables = write_table(out_dir, "table1", table, csv);
  files.insert(files.begin(), tables.begin(), tables.end());
  return files;
}

namespace {

// The checkpoint of a fine-tuning record's expert: its artifacts' copy where this machine has
// it, else the copy its pre-training sweep kept in <store>/experts/ (committed); "" if neither.
std::string expert_checkpoint_of(const json& record) {
  const json& e = record.at("metrics").at("expert");
  const std::string artifact = e.at("checkpoint");
  if (fs::exists(artifact)) return artifact;
  const json& p = record.value("params", json::object());
  if (!p.contains("expert") || !p["expert"].is_object() || !p["expert"].contains("store") ||
      !e.contains("id"))
    return "";
  const fs::path kept = fs::path(p["expert"]["store"].get<std::string>()) / "experts" /
                        (e["id"].get<std::string>() + ".ckpt");
  return fs::exists(kept) ? kept.string() : "";
}

// Fig. 7 of the curriculum paper: action probabilities over the target map, for the first seed
// of every arm after fine-tuning (and, for an expert, before it).
std::vector<std::string> write_heat_maps(const std::string& out_dir, const Group& g) {
  std::vector<std::string> files;
  const json& r = g.records.front();
  const json& m = r.at("metrics");
  const A3cConfig cfg = parse_a3c_config(m.at("config"));
  const std::string stem =
      (fs::path(out_dir) / ("heatmap_" + file_tag(g.setup) + "_" + file_tag(g.arm))).string();
  const std::string final_ckpt =
      (fs::path(out_dir) / m.at("checkpoint").get<std::string>()).string();
  if (fs::exists(final_ckpt)) {
    write_heat_map_png(stem + ".png", action_heat_map(cfg, load_params(final_ckpt, cfg)));
    files.push_back(stem + ".png");
  }
  if (m.contains("expert") && m["expert"].is_object()) {
    const std::string expert = expert_checkpoint_of(r);
    if (!expert.empty()) {
      write_heat_map_png(stem + "_before_finetuning.png",
                         action_heat_map(cfg, load_params(expert, cfg)));
      files.push_back(stem + "_before_finetuning.png");
    }
  }
  return files;
}

}  // namespace

namespace {

// One arm of table 2: its summary, runs, experts' pre-training and (not the baseline) the tests
// against the baseline of the same setup.
json finetune_arm(const Group& g, const std::vector<Group>& groups) {
  std::vector<CensoredValue> steps;
  json runs = json::array(), pre = json::array();
  std::int64_t failed = 0;
  for (const auto& r : g.records) {
    steps.push_back(steps_of(r));
    runs.push_back(run_row(r));
    const json& e = r.at("metrics").at("expert");
    if (e.is_object()) {
      pre.push_back(e.at("pretrain_success"));
      failed += e.at("failed").get<bool>();
    }
  }
  json arm = arm_summary(steps);
  arm["runs"] = runs;
  arm["steps_per_seed"] = per_seed(steps);
  if (!pre.empty()) {
    arm["pretrain_success"] = pre;
    arm["from_failed_pretraining"] = failed;
  }
  const auto base = std::find_if(groups.begin(), groups.end(), [&](const Group& b) {
    return b.setup == g.setup && b.arm == "baseline";
  });
  if (base != groups.end() && g.arm != "baseline") {
    std::vector<CensoredValue> b;
    for (const auto& r : base->records) b.push_back(steps_of(r));
    arm["vs_baseline"] = comparison(b, steps);
  }
  return arm;
}

const char* const kTable2Header =
    "setup,arm,n,converged,censored,mean,std,ci95_low,ci95_high,median,q1,q3,median_ci_low,"
    "median_ci_high,km_median,welch_t,welch_df,welch_p,mann_whitney_u,mann_whitney_p,gehan_z,"
    "gehan_p,from_failed_pretraining,steps_per_seed\n";

std::string table2_row(const std::string& setup, const std::string& name, const json& arm) {
  const json cmp = arm.value("vs_baseline", json::object());
  const auto get = [&](const char* test, const char* key) {
    return cmp.contains(test) ? num(cmp[test][key].get<double>()) : std::string();
  };
  const auto value = [](const json& j) { return j.is_null() ? Summary::kNaN : j.get<double>(); };
  const auto d = [&](const char* key) { return num(value(arm[key])); };
  std::string row = setup + "," + name + "," + std::to_string(arm["n"].get<int>()) + "," +
                    std::to_string(arm["converged"].get<std::int64_t>()) + "," +
                    std::to_string(arm["censored"].get<std::int64_t>());
  for (const std::string& v :
       {d("mean"), d("std"), num(value(arm["ci95"][0])), num(value(arm["ci95"][1])), d("median"),
        d("q1"), d("q3"), num(arm["median_ci"][0].get<double>()),
        num(arm["median_ci"][1].get<double>()),
        arm["km_median"].is_null() ? std::string("not reached") : d("km_median"),
        get("welch_baseline_minus_arm", "t"), get("welch_baseline_minus_arm", "df"),
        get("welch_baseline_minus_arm", "p"), get("mann_whitney", "u_baseline"),
        get("mann_whitney", "p"), get("gehan", "z"), get("gehan", "p"),
        arm.contains("from_failed_pretraining")
            ? std::to_string(arm["from_failed_pretraining"].get<std::int64_t>())
            : std::string(),
        arm["steps_per_seed"].get<std::string>()})
    row += "," + v;
  return row + "\n";
}

}  // namespace

std::vector<std::string> write_finetune_report(const std::string& out_dir,
                                               const std::vector<json>& records) {
  std::vector<std::string> files;
  json table = {{"what",
                 "agent steps on the target map until the running success of the last "
                 "training episodes first reached the threshold; a run that did not is "
                 "censored at its cap"},
                {"setups", json::object()}};
  std::string csv = kTable2Header;
  const auto groups = group_records(records);
  for (const Group& g : groups) {
    const json arm = finetune_arm(g, groups);
    table["setups"][g.setup][g.arm] = arm;
    csv += table2_row(g.setup, g.arm, arm);
    files.push_back(write_curves(out_dir, "target", g));
    for (auto& f : write_heat_maps(out_dir, g)) files.push_back(f);
  }
  const auto tables = write_table(out_dir, "table2", table, csv);
  files.insert(files.begin(), tables.begin(), tables.end());
  return files;
}

namespace {

// A generalization run's steps until its test probe first reached the threshold, censored at its
// cap; nullopt for a run without a threshold (a fixed budget).
std::optional<CensoredValue> test_steps_of(const json& r) {
  const json& m = r.at("metrics");
  const json& t = m.value("test_steps_to_threshold", json(nullptr));
  if (t.is_number()) return CensoredValue{t.get<double>(), false};
  const json& c = m.value("censored_at", json(nullptr));
  if (c.is_number()) return CensoredValue{c.get<double>(), true};
  return std::nullopt;
}

}  // namespace

std::vector<std::string> write_generalize_report(const std::string& out_dir,
                                                 const std::vector<json>& records) {
  // Only the runs with a test threshold ('stop_at_test') have steps to compare.
  std::vector<json> timed;
  for (const auto& r : records)
    if (test_steps_of(r)) timed.push_back(r);
  if (timed.empty()) return {};
  json table = {{"what",
                 "agent steps of a run (fine-tuning steps for an expert's arm) until its probe on "
                 "the test levels first reached the threshold; a run that did not is censored at "
                 "its cap. Tests against the arm 'scratch' of the same setup"},
                {"setups", json::object()}};
  std::string csv = kTable2Header;
  const auto groups = group_records(timed);
  for (const Group& g : groups) {
    std::vector<CensoredValue> steps;
    json runs = json::array();
    for (const auto& r : g.records) {
      steps.push_back(*test_steps_of(r));
      const json& m = r.at("metrics");
      runs.push_back({{"id", r.at("id")},
                      {"seed", r.at("seed")},
                      {"steps_to_threshold", steps_json(steps.back())},
                      {"expert", m.value("expert", json(nullptr))},
                      {"success", m.at("success")},
                      {"commit", r.at("timing").value("commit", "unknown")}});
    }
    json arm = arm_summary(steps);
    arm["runs"] = runs;
    arm["steps_per_seed"] = per_seed(steps);
    const auto base = std::find_if(groups.begin(), groups.end(), [&](const Group& b) {
      return b.setup == g.setup && b.arm == "scratch";
    });
    if (base != groups.end() && g.arm != "scratch") {
      std::vector<CensoredValue> b;
      for (const auto& r : base->records) b.push_back(*test_steps_of(r));
      arm["vs_baseline"] = comparison(b, steps);
    }
    table["setups"][g.setup][g.arm] = arm;
    csv += table2_row(g.setup, g.arm, arm);
  }
  return write_table(out_dir, "steps_to_test_threshold", table, csv);
}

}  // namespace shoal::a3c
