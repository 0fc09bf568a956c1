#include "sweep/worldmodel_runner.h"

#include <chrono>
#include <filesystem>

#include "batch_envs/config.h"
#include "core/error.h"
#include "learners/world_model/evaluate.h"
#include "learners/world_model/report.h"
#include "learners/world_model/split.h"
#include "learners/world_model/trainer.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;
const char* const kKind = "worldmodel";
// Planner games of every run start here: the same games for every configuration of a seed.

// The learner keys a run parameter sets, or the runner fixes (run control), so that `learner`
// may not set them.
const char* const kReserved[] = {"ops",
                                 "h_max",
                                 "samples",
                                 "batch",
                                 "lr",
                                 "split",
                                 "data_dir",
                                 "seed",
                                 "threads",
                                 "time_budget_s",
                                 "log",
                                 "checkpoint",
                                 "resume",
                                 "progress",
                                 "eval_every_rounds",
                                 "checkpoint_every_rounds"};

std::string ops_of(const std::string& game) {
  if (game == "linear" || game == "linear4") return "linear4";  // the author's 4-action game
  if (game == "complex") return "complex";
  throw ConfigError(std::string(kKind) + ": config key 'game' = \"" + game +
                    "\", expected \"linear\", \"linear4\" or \"complex\"");
}

// The learner config of a run: `learner` plus the run parameters and fixed run control.
json learner_config(const json& p, std::uint64_t seed, int threads) {
  const json& extra = p.at("learner");
  if (!extra.is_object())
    throw ConfigError(std::string(kKind) + ": config key 'learner' = " + extra.dump() +
                      " must be an object of learner config keys");
  for (const char* key : kReserved)
    if (extra.contains(key))
      throw ConfigError(std::string(kKind) + ": config key 'learner." + key +
                        "' is set by the run (a run parameter or run control), not by 'learner'");
  json c = extra;
  c["ops"] = ops_of(config_string(kKind, p, "game"));
  c["h_max"] = config_int(kKind, p, "h_max", 1, 64);
  c["samples"] = config_int(kKind, p, "samples", 1, std::int64_t{1} << 50);
  c["batch"] = config_int(kKind, p, "batch", 1, 1 << 20);
  c["lr"] = config_double(kKind, p, "lr");
  c["split"] = config_string(kKind, p, "split");
  c["data_dir"] = config_string(kKind, p, "data_dir");
  c["seed"] = seed;
  c["threads"] = threads;
  c["time_budget_s"] = 0;  // a sample budget only: the metrics must not depend on the clock
  c["eval_every_rounds"] = 0;
  c["checkpoint_every_rounds"] = 0;
  c["log"] = "";
  c["checkpoint"] = "";
  c["progress"] = false;
  return c;
}

void validate(const json& p) {
  wm::parse_config(learner_config(p, 0, 1));  // the learner's own checks (lr > 0, split, ...)
  config_int(kKind, p, "eval_games", 1, 1 << 24);
  config_int(kKind, p, "depth", 1, 8);
  const auto nmi = config_int(kKind, p, "nmi_sequences", 0, 1 << 24);
  if (nmi > 0 && nmi < 10)
    throw ConfigError(std::string(kKind) + ": config key 'nmi_sequences' = " + std::to_string(nmi) +
                      " must be 0 (no NMI) or at least 10 (the clusters)");
  config_int(kKind, p, "nmi_steps", 0, 1000);
  config_int(kKind, p, "kmeans_restarts", 1, 1 << 20);
  config_int(kKind, p, "kmeans_iterations", 1, 1 << 20);
}

// Rounds between a sweep run's resume files (10 rounds: 100,000 subsequences, about half a
// minute on one core).
constexpr std::int64_t kResumeEveryRounds = 10;
constexpr const char* kModelFile = "model.ckpt";

RunOutput run_worldmodel(const json& p, std::uint64_t seed, const RunContext& ctx) {
  validate(p);
  json config = learner_config(p, mix_seed(seed), ctx.threads);
  // Inside a sweep a run keeps a resume file in its artifacts, so that a run killed mid-way (a
  // session's end) continues where it was and ends with the same bits (Trainer::resume).
  std::filesystem::path resume, dir;
  if (!ctx.out_dir.empty() && !ctx.run_id.empty()) {
    dir = std::filesystem::path(ctx.out_dir) / "artifacts" / ctx.run_id;
    std::filesystem::create_directories(dir);
    resume = dir / "resume.ckpt";
    config["resume"] = resume.string();
    config["checkpoint_every_rounds"] = kResumeEveryRounds;
  }
  wm::Trainer trainer(wm::parse_config(config));
  const double train_s = trainer.run();
  // And the trained model, for evaluations the record does not have (`shoal worldmodel eval
  // --checkpoint <out>/artifacts/<id>/model.ckpt`, e.g. --images trained). Written only at the
  // end, so a model.ckpt there is always a finished run's.
  if (!dir.empty()) trainer.save((dir / kModelFile).string());

  wm::ModelEvalOptions eo;
  eo.games = config_int(kKind, p, "eval_games", 1, 1 << 24);
  eo.depth = config_int(kKind, p, "depth", 1, 8);
  eo.seed = seed;
  eo.nmi_sequences = config_int(kKind, p, "nmi_sequences", 0, 1 << 24);
  eo.nmi_steps = config_int(kKind, p, "nmi_steps", 0, 1000);
  eo.kmeans.restarts = config_int(kKind, p, "kmeans_restarts", 1, 1 << 20);
  eo.kmeans.max_iterations = config_int(kKind, p, "kmeans_iterations", 1, 1 << 20);
  eo.kmeans.seed = seed;
  eo.nmi_seed = worldmodel_nmi_seed(seed);
  eo.parallel = {ctx.threads, 0};
  const wm::ModelEval ev =
      wm::evaluate_model(trainer.model(), trainer.params().data(), trainer.eval_source(), eo);
  const wm::PlannerEval& pe = ev.planner;
  RunOutput out;
  auto& m = out.metrics;
  m["game"] = wm::game_name(config_string(kKind, p, "game"));
  m["h_max"] = trainer.config().h_max;
  m["split"] = trainer.split().name;
  m["train_images"] = trainer.split().train->count;
  m["eval_images"] = trainer.split().eval->count;
  m["samples"] = trainer.samples();
  m["games"] = pe.games;
  m["successes"] = pe.successes;
  m["success"] = pe.success_rate();
  m["mean_plan_length"] = pe.mean_plan_length;
  m["by_distance"] = wm::success_by_distance(pe);
  if (ev.nmi) m["nmi"] = ev.nmi->nmi;
  out.timing["train_seconds"] = train_s;
  out.timing["eval_seconds"] = ev.seconds;
  // This process's rate: a resumed run trained only the samples after its resume file.
  const auto trained_here = trainer.samples() - trainer.resumed_samples();
  out.timing["samples_per_s"] = train_s > 0 ? static_cast<double>(trained_here) / train_s : 0.0;
  out.timing["resumed"] = trainer.resumed();
  if (!resume.empty()) std::filesystem::remove(resume);  // the record is what is kept
  return out;
}

// success.csv / nmi.csv and their plots from the records (learners/world_model/report.h).
std::vector<std::string> report(const std::string& out_dir, const std::vector<json>& records) {
  std::vector<json> results;
  for (const auto& r : records) {
    const json& m = r.at("metrics");
    json e = {{"game", m.at("game")},
              {"h_max", m.at("h_max")},
              {"split", m.at("split")},
              {"success", m.at("success")},
              {"games", m.at("games")},
              {"samples", m.at("samples")},
              {"train_seconds", r.at("timing").value("train_seconds", 0.0)}};
    if (m.contains("nmi")) e["nmi"] = m.at("nmi");
    results.push_back(e);
  }
  return wm::write_report(results, out_dir);
}

}  // namespace

std::uint64_t worldmodel_nmi_seed(std::uint64_t run_seed) { return mix_seed(run_seed) ^ 0x5eedull; }

RunnerKind worldmodel_runner() {
  return {"the thesis' world model: train for a sample budget, evaluate on held-out digits",
          {{"game", "complex"},
           {"h_max", 4},
           {"samples", 1000000},
           {"batch", 16},
           {"lr", 1e-4},
           {"split", "auto"},
           {"data_dir", ""},
           {"eval_games", 500},
           {"depth", 5},
           {"nmi_sequences", 3200},
           {"nmi_steps", 20},
           {"kmeans_restarts", 100},
           {"kmeans_iterations", 300},
           {"learner", json::object()}},
          run_worldmodel,
          validate,
          report};
}

}  // namespace shoal::sweep
