// `shoal worldmodel train|eval|report|bench`: the thesis' world model (docs/world_model.md). The
// grid over games and h_max is a sweep config, run by `shoal sweep` (sweeps/seed000_thesis.json).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>

#include "apps/commands.h"
#include "core/error.h"
#include "learners/world_model/bench.h"
#include "learners/world_model/evaluate.h"
#include "learners/world_model/report.h"
#include "learners/world_model/split.h"
#include "learners/world_model/trainer.h"
#include "sweep/worldmodel_runner.h"

namespace shoal::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using wm::game_name;

struct TrainArgs {
  std::string config, out = "worldmodel_runs/complex_h4", ops = "complex";
  int64_t h_max = 4, samples = -1, batch = -1;
  double time_budget = -1, lr = -1;
  int threads = 2;
  uint64_t seed = 1;
  bool eval = false;
  bool resume = false;  // keep <out>/resume.ckpt and continue from it
};

struct EvalArgs {
  std::string checkpoint, out;
  int64_t games = 500, depth = 5, nmi_sequences = 3200, nmi_steps = 20, restarts = 100,
          iterations = 300;
  std::string norm = "geometric", images = "held-out";
  int threads = 2;
  uint64_t seed = 7;
  std::optional<uint64_t> nmi_seed;  // default: the sweep's, from seed
};

json train_config(const TrainArgs& a, const std::string& out) {
  json c = a.config.empty() ? json::object() : parse_json_option("--config", a.config);
  if (!c.contains("ops")) c["ops"] = a.ops;
  if (!c.contains("h_max")) c["h_max"] = a.h_max;
  if (a.samples >= 0) c["samples"] = a.samples;
  if (a.batch > 0) c["batch"] = a.batch;
  if (a.time_budget >= 0) c["time_budget_s"] = a.time_budget;
  if (a.lr > 0) c["lr"] = a.lr;
  c["threads"] = a.threads;
  c["seed"] = a.seed;
  c["log"] = (fs::path(out) / "train.jsonl").string();
  c["checkpoint"] = (fs::path(out) / "model.ckpt").string();
  if (a.resume) c["resume"] = (fs::path(out) / "resume.ckpt").string();
  return c;
}

void write_json(const fs::path& path, const json& j) {
  std::ofstream f(path);
  f << j.dump(2) << "\n";
  if (!f) throw FileError(path.string() + ": cannot write");
}

uint64_t nmi_seed_of(const EvalArgs& a) {
  return a.nmi_seed ? *a.nmi_seed : sweep::worldmodel_nmi_seed(a.seed);
}

// The evaluation's NMI per simulated step into result, nmi.csv and pca.png.
void write_nmi(const EvalArgs& a, const wm::NmiEval& ne, const wm::DataSplit& split,
               const fs::path& out, json& result) {
  std::ofstream csv(out / "nmi.csv");
  csv << "step,nmi,split\n";
  std::printf("NMI by simulated step:");
  for (std::size_t j = 0; j < ne.nmi.size(); ++j) {
    csv << j << ',' << ne.nmi[j] << ',' << split.name << '\n';
    std::printf(" %zu:%.3f", j, ne.nmi[j]);
  }
  std::printf("\n");
  result["nmi"] = ne.nmi;
  result["nmi_sequences"] = a.nmi_sequences;
  result["kmeans_restarts"] = a.restarts;
  result["nmi_norm"] = a.norm;
  result["nmi_seed"] = nmi_seed_of(a);
  wm::write_pca_png((out / "pca.png").string(), ne);
}

void run_eval(const EvalArgs& a) {
  if (a.norm != "arithmetic" && a.norm != "geometric")
    throw InvalidArgument("--norm '" + a.norm + "', expected geometric or arithmetic");
  const auto loaded = wm::load_world_model(a.checkpoint);
  const fs::path out = a.out.empty() ? fs::path(a.checkpoint).parent_path() : fs::path(a.out);
  fs::create_directories(out.empty() ? fs::path(".") : out);
  // Evaluation draws from the images the model did not train on (those of its data split),
  // unless --images trained asks for the others.
  const wm::DataSplit split = wm::load_data_split(loaded.config.data_dir, loaded.config.split);
  const auto pool = wm::evaluation_pool(split, a.images);
  wm::GameSource source(loaded.config.ops, pool, loaded.config.max_game_steps, a.threads);
  std::printf("split %s: evaluating on %d %s images (%s)\n", split.name.c_str(), pool->count,
              a.images.c_str(), pool->source.c_str());
  wm::ModelEvalOptions eo;
  eo.games = a.games;
  eo.depth = a.depth;
  eo.seed = a.seed;
  eo.nmi_sequences = a.nmi_sequences;
  eo.nmi_steps = a.nmi_steps;
  eo.kmeans.restarts = a.restarts;
  eo.kmeans.max_iterations = a.iterations;
  eo.kmeans.seed = a.seed;
  eo.norm = a.norm == "arithmetic" ? wm::NmiNorm::Arithmetic : wm::NmiNorm::Geometric;
  eo.nmi_seed = nmi_seed_of(a);
  eo.parallel = {a.threads, 0};
  const wm::ModelEval ev = wm::evaluate_model(*loaded.model, loaded.params.data(), source, eo);
  const wm::PlannerEval& pe = ev.planner;
  std::printf(
      "planner: %lld/%lld games reached the goal within the plan (%.3f), mean plan %.2f steps, "
      "%.0f plans/s\n",
      static_cast<long long>(pe.successes), static_cast<long long>(pe.games), pe.success_rate(),
      pe.mean_plan_length, pe.games / std::max(1e-9, pe.seconds_planning));
  std::printf("by the start's distance to the goal:");
  for (const auto& [d, games, successes] : wm::success_by_distance(pe))
    std::printf(" %s%lld/%lld", d > 0 ? (std::to_string(d) + ": ").c_str() : "unreachable: ",
                static_cast<long long>(successes), static_cast<long long>(games));
  std::printf("\n");
  json result = {{"ops", loaded.config.ops},
                 {"game", game_name(loaded.config.ops)},
                 {"h_max", loaded.config.h_max},
                 {"split", split.name},
                 {"images", a.images},
                 {"train_images", split.train->count},
                 {"eval_images", split.eval->count},
                 {"samples", loaded.meta.value("samples", 0)},
                 {"train_seconds", loaded.meta.value("train_seconds", 0.0)},
                 {"games", pe.games},
                 {"success", pe.success_rate()},
                 {"mean_plan_length", pe.mean_plan_length},
                 {"by_distance", wm::success_by_distance(pe)},
                 {"depth", a.depth}};
  if (ev.nmi) write_nmi(a, *ev.nmi, split, out, result);
  result["eval_seconds"] = ev.seconds;
  write_json(out / "eval.json", result);
  std::printf("wrote %s\n", (out / "eval.json").string().c_str());
}

double run_train(const TrainArgs& a, const std::string& out) {
  fs::create_directories(out);
  wm::Trainer trainer(wm::parse_config(train_config(a, out)));
  std::printf("training %s, h_max %lld -> %s\n", trainer.config().ops.c_str(),
              static_cast<long long>(trainer.config().h_max), out.c_str());
  const double seconds = trainer.run();
  // Record the wall time in the checkpoint's meta for the report.
  auto ck = trainer.checkpoint();
  ck.meta["train_seconds"] = seconds;
  nn::save_checkpoint(trainer.config().checkpoint_path, ck);
  std::printf("trained %lld samples in %.1f s\n", static_cast<long long>(trainer.samples()),
              seconds);
  return seconds;
}

// Collects <runs>/*/eval.json into the report's CSVs and plots (learners/world_model/report.h).
void run_report(const std::string& runs, const std::string& out_dir) {
  std::vector<json> evals;
  for (const auto& entry : fs::directory_iterator(runs)) {
    const auto p = entry.path() / "eval.json";
    if (!fs::exists(p)) continue;
    std::ifstream f(p);
    json e = json::parse(f);
    // eval.json files written before the data split evaluated on the trained-on images.
    if (!e.contains("split")) e["split"] = "none";
    evals.push_back(e);
  }
  if (evals.empty()) throw FileError(runs + ": no */eval.json found");
  const auto files = wm::write_report(evals, out_dir.empty() ? runs : out_dir);
  for (const auto& f : files) std::printf("wrote %s\n", f.c_str());
}

void run_bench(const std::vector<int>& threads, int64_t batch, int64_t steps, int64_t games,
               double seconds, int reps) {
  // frac: the kernel's GFLOP/s over the GEMM's in the same run (FLOPs counted from the shapes);
  // fma: the encoder's forward + backward over the FMA units' peak of the same run.
  std::printf("%7s %10s %9s %14s %9s %7s %9s %9s %7s %10s %9s %7s %10s %9s %7s %7s\n", "threads",
              "gemm GF/s", "fma GF/s", "transitions/s", "GF/s", "frac", "plans/s", "GF/s", "frac",
              "encodes/s", "GF/s", "frac", "enc f+b/s", "GF/s", "frac", "fma");
  for (int t : threads) {
    const auto r = wm::bench_kernels(t, batch, steps, games, seconds, reps);
    const double g = r.gemm_gflops;
    std::printf(
        "%7d %10.1f %9.1f %14.4g %9.1f %7.3f %9.1f %9.1f %7.3f %10.4g %9.1f %7.3f %10.4g %9.1f "
        "%7.3f %7.3f\n",
        t, g, r.fma_gflops, r.transitions_per_s, r.rollout_gflops, r.rollout_gflops / g,
        r.plans_per_s, r.plan_gflops, r.plan_gflops / g, r.encodes_per_s, r.encode_gflops,
        r.encode_gflops / g, r.encoder_train_per_s, r.encoder_train_gflops,
        r.encoder_train_gflops / g, r.encoder_train_gflops / r.fma_gflops);
    std::fflush(stdout);
  }
}

void add_train(CLI::App* cmd) {
  auto ta = std::make_shared<TrainArgs>();
  auto* t = cmd->add_subcommand("train", "Train E, T, G on random MnistGame-v0 games");
  t->add_option("--config", ta->config, "Learner config as JSON (see docs/world_model.md)");
  t->add_option("--out", ta->out, "Run directory (model.ckpt, train.jsonl)")->capture_default_str();
  t->add_option("--ops", ta->ops, "Game: complex | linear4 | an op list")->capture_default_str();
  t->add_option("--h-max", ta->h_max, "Longest training subsequence")->capture_default_str();
  t->add_option("--samples", ta->samples, "Subsequences to train on (default: config)");
  t->add_option("--time-budget", ta->time_budget, "Stop after this many seconds");
  t->add_option("--batch", ta->batch, "Batch size (default: config, 16)");
  t->add_option("--lr", ta->lr, "Adam learning rate (default: config, 1e-4)");
  t->add_option("--threads", ta->threads, "Threads")->capture_default_str();
  t->add_option("--seed", ta->seed, "Seed")->capture_default_str();
  t->add_flag("--resume", ta->resume,
              "Continue from <out>/resume.ckpt when it is there, and write it every "
              "checkpoint_every_rounds rounds (same final parameters as an uninterrupted run)");
  t->add_flag("--eval", ta->eval, "Evaluate (500 games, NMI) after training");
  t->callback([ta] {
    run_train(*ta, ta->out);
    if (ta->eval) {
      EvalArgs e;
      e.checkpoint = (fs::path(ta->out) / "model.ckpt").string();
      e.threads = ta->threads;
      run_eval(e);
    }
  });
}

void add_eval(CLI::App* cmd) {
  auto ea = std::make_shared<EvalArgs>();
  auto* e = cmd->add_subcommand("eval", "Planner success and NMI per simulated step");
  e->add_option("--checkpoint", ea->checkpoint, "model.ckpt of a run")->required();
  e->add_option("--out", ea->out, "Output directory (default: the checkpoint's)");
  e->add_option("--games", ea->games, "Planner games")->capture_default_str();
  e->add_option("--depth", ea->depth, "BFS depth")->capture_default_str();
  e->add_option("--nmi-sequences", ea->nmi_sequences, "NMI sequences (0 to skip NMI)")
      ->capture_default_str();
  e->add_option("--nmi-steps", ea->nmi_steps, "Simulated steps")->capture_default_str();
  e->add_option("--restarts", ea->restarts, "k-means++ restarts")->capture_default_str();
  e->add_option("--iterations", ea->iterations, "k-means iterations at most")
      ->capture_default_str();
  e->add_option("--norm", ea->norm, "NMI normalisation: geometric | arithmetic")
      ->capture_default_str();
  e->add_option("--threads", ea->threads, "Threads")->capture_default_str();
  e->add_option("--seed", ea->seed,
                "Evaluation seed (a sweep record's seed plans the record's games again)")
      ->capture_default_str();
  e->add_option("--nmi-seed", ea->nmi_seed,
                "Seed of the NMI's start images and action sequences (default: the one a sweep "
                "run of --seed draws with, so a record's NMI comes out again)");
  e->add_option("--images", ea->images,
                "Games from the split's held-out images or from the trained-on ones: held-out | "
                "trained")
      ->capture_default_str();
  e->callback([ea] { run_eval(*ea); });
}

void add_report(CLI::App* cmd) {
  auto runs = std::make_shared<std::string>("worldmodel_runs");
  auto rout = std::make_shared<std::string>();
  auto* r = cmd->add_subcommand("report", "Collect */eval.json into CSVs and plots");
  r->add_option("--runs", *runs, "Directory of run directories")->capture_default_str();
  r->add_option("--out", *rout, "Output directory (default: --runs)");
  r->callback([runs, rout] { run_report(*runs, *rout); });
}

void add_bench(CLI::App* cmd) {
  auto bt = std::make_shared<std::vector<int>>(std::vector<int>{1, 2});
  auto bb = std::make_shared<int64_t>(4096);
  auto bs = std::make_shared<int64_t>(8);
  auto bg = std::make_shared<int64_t>(256);
  auto bsec = std::make_shared<double>(0.5);
  auto breps = std::make_shared<int>(3);
  auto* b =
      cmd->add_subcommand("bench", "Rollout transitions/s, BFS plans/s, fraction of GEMM peak");
  b->add_option("--threads", *bt, "Thread count(s)")->capture_default_str();
  b->add_option("--batch", *bb, "Rollout batch (latents)")->capture_default_str();
  b->add_option("--steps", *bs, "Rollout steps")->capture_default_str();
  b->add_option("--plan-games", *bg, "Games per plan() call")->capture_default_str();
  b->add_option("--seconds", *bsec, "Seconds per repetition")->capture_default_str();
  b->add_option("--repetitions", *breps, "Repetitions (median)")->capture_default_str();
  b->callback([=] { run_bench(*bt, *bb, *bs, *bg, *bsec, *breps); });
}

}  // namespace

void add_worldmodel_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("worldmodel",
                                 "The thesis' reward-prediction world model (docs/world_model.md)");
  cmd->require_subcommand(1);
  add_train(cmd);
  add_eval(cmd);
  add_report(cmd);
  add_bench(cmd);
}

}  // namespace shoal::cli
