#include "learners/a3c/experiment.h"

#include <chrono>
#include <filesystem>
#include <fstream>

#include "kernels/error.h"
#include "learners/a3c/evaluate.h"
#include "learners/a3c/trainer.h"

namespace shoal::a3c {
namespace {

A3cConfig with_env(const nlohmann::json& base, std::uint64_t seed, const nlohmann::json& maps,
                   bool rpp, bool spr, bool fm) {
  nlohmann::json j = base;
  j["seed"] = seed;
  nlohmann::json env = j.contains("env") ? j["env"] : nlohmann::json::object();
  env["maps"] = maps;
  env["rpp"] = rpp;
  env["spr"] = spr;
  env["fm"] = fm;
  j["env"] = env;
  return parse_a3c_config(j);
}

// Trains until convergence or `max_steps`, logging JSONL to `log_path`.
TargetRun run_target(Trainer& t, std::int64_t max_steps, double threshold,
                     const std::string& log_path, bool progress) {
  std::ofstream log(log_path);
  if (!log) throw FileError(log_path + ": cannot write the training log");
  const auto start = std::chrono::steady_clock::now();
  t.set_success_threshold(threshold);
  t.train(
      max_steps, threshold, [&](const TrainProgress& p) { log << to_json(p).dump() << '\n'; },
      progress);
  TargetRun r;
  r.seed = t.config().seed;
  const auto p = t.progress();
  r.converged = p.converged_at >= 0;
  r.steps = r.converged ? p.converged_at : max_steps;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return r;
}

std::vector<double> steps_of(const std::vector<TargetRun>& runs) {
  std::vector<double> v;
  for (const auto& r : runs) v.push_back(static_cast<double>(r.steps));
  return v;
}

nlohmann::json runs_json(const std::vector<TargetRun>& runs) {
  nlohmann::json a = nlohmann::json::array();
  for (const auto& r : runs)
    a.push_back(
        {{"seed", r.seed}, {"converged", r.converged}, {"steps", r.steps}, {"seconds", r.seconds}});
  return a;
}

nlohmann::json summary_json(const Summary& s) {
  return {{"n", s.n}, {"mean", s.mean}, {"std", s.std}, {"ci95", {s.ci_low, s.ci_high}}};
}

}  // namespace

std::vector<std::string> concept_maps(const std::string& category) {
  if (category == "ladder")
    return {"monster_kong/ladder_1a.csv", "monster_kong/ladder_1b.csv",
            "monster_kong/ladder_2a.csv", "monster_kong/ladder_2b.csv",
            "monster_kong/ladder_3.csv"};
  if (category == "fire")
    return {"monster_kong/fire_1a.csv", "monster_kong/fire_1b.csv", "monster_kong/fire_2a.csv",
            "monster_kong/fire_2b.csv", "monster_kong/fire_3.csv"};
  throw InvalidArgument("concept_maps: category '" + category + "' must be \"ladder\" or \"fire\"");
}

nlohmann::json CurriculumResult::to_json() const {
  return {{"baseline", runs_json(baseline)},
          {"expert", runs_json(expert)},
          {"pretrain_success", pretrain_success},
          {"baseline_summary", summary_json(baseline_summary)},
          {"expert_summary", summary_json(expert_summary)},
          {"welch_baseline_minus_expert",
           {{"t", welch.t},
            {"df", welch.df},
            {"p_two_sided", welch.p_two_sided},
            {"diff", welch.diff},
            {"ci95", {welch.ci_low, welch.ci_high}}}}};
}

CurriculumResult run_curriculum(const CurriculumOptions& o) {
  std::filesystem::create_directories(o.out_dir);
  const nlohmann::json target = nlohmann::json::array({o.target});
  nlohmann::json pre_maps = nlohmann::json::array();
  for (const auto& m : concept_maps(o.category)) pre_maps.push_back(m);
  CurriculumResult res;
  for (int k = 0; k < o.seeds; ++k) {
    const std::uint64_t seed = o.first_seed + static_cast<std::uint64_t>(k);
    const std::string tag = "seed" + std::to_string(seed);

    // Baseline: the target map from scratch.
    const A3cConfig base_cfg = with_env(o.base, seed, target, false, false, false);
    Trainer baseline(base_cfg);
    res.baseline.push_back(run_target(baseline, o.max_steps, o.threshold,
                                      o.out_dir + "/baseline_" + tag + ".jsonl", o.progress));

    // Expert: pre-train on the concept maps, then fine-tune on the target (fresh optimizer).
    const A3cConfig pre_cfg = with_env(o.base, seed, pre_maps, o.rpp, o.spr, o.fm);
    Trainer pre(pre_cfg);
    {
      std::ofstream log(o.out_dir + "/pretrain_" + tag + ".jsonl");
      pre.train(
          o.pretrain_steps, 2.0, [&](const TrainProgress& p) { log << to_json(p).dump() << '\n'; },
          o.progress);
    }
    res.pretrain_success.push_back(
        evaluate_policy(pre_cfg, pre.params(), o.eval_episodes, 1000 + seed).success_rate());
    const A3cConfig fine_cfg = with_env(o.base, seed + 100000, target, false, false, false);
    Trainer fine(fine_cfg);
    fine.set_params(pre.params());
    if (k == 0) {
      write_heat_map_png(o.out_dir + "/heatmap_expert_pretrained.png",
                         action_heat_map(fine_cfg, pre.params()));
    }
    res.expert.push_back(run_target(fine, o.max_steps, o.threshold,
                                    o.out_dir + "/expert_" + tag + ".jsonl", o.progress));
    if (k == 0) {
      write_heat_map_png(o.out_dir + "/heatmap_expert_finetuned.png",
                         action_heat_map(fine_cfg, fine.params()));
      write_heat_map_png(o.out_dir + "/heatmap_baseline.png",
                         action_heat_map(base_cfg, baseline.params()));
    }
    std::ofstream(o.out_dir + "/partial.json") << res.to_json().dump(2) << '\n';
  }
  const auto b = steps_of(res.baseline), e = steps_of(res.expert);
  res.baseline_summary = summarize(b);
  res.expert_summary = summarize(e);
  if (b.size() >= 2) res.welch = welch_t_test(b, e);
  std::ofstream(o.out_dir + "/summary.json") << res.to_json().dump(2) << '\n';
  return res;
}

}  // namespace shoal::a3c
