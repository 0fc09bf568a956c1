// `shoal worldmodel train|eval|report|sweep|bench`: the seed-000 world model (SPEC §3.3).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>

#include "apps/commands.h"
#include "io/svg_plot.h"
#include "kernels/error.h"
#include "learners/world_model/bench.h"
#include "learners/world_model/evaluate.h"
#include "learners/world_model/trainer.h"

namespace shoal::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The author's planner success by training h_max (SPEC §3.3 table).
const std::map<std::string, std::vector<double>>& author_success() {
  static const std::map<std::string, std::vector<double>> t = {
      {"linear", {.534, .508, .794, .866, .974, .946}},
      {"complex", {.432, .688, .912, .978, .984, .986, .986, .982}}};
  return t;
}

// "linear4" (the author's 4-action linear game) and "linear" report as the linear game.
std::string game_name(const std::string& ops) {
  if (ops == "linear4" || ops == "linear") return "linear";
  if (ops == "complex") return "complex";
  return ops;
}

struct TrainArgs {
  std::string config, out = "worldmodel_runs/complex_h4", ops = "complex";
  int64_t h_max = 4, samples = -1, batch = -1;
  double time_budget = -1, lr = -1;
  int threads = 2;
  uint64_t seed = 1;
  bool eval = false;
};

struct EvalArgs {
  std::string checkpoint, out;
  int64_t games = 500, depth = 5, nmi_sequences = 3200, nmi_steps = 20, restarts = 100,
          iterations = 300;
  std::string norm = "geometric";
  int threads = 2;
  uint64_t seed = 7;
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
  return c;
}

void write_json(const fs::path& path, const json& j) {
  std::ofstream f(path);
  f << j.dump(2) << "\n";
  if (!f) throw FileError(path.string() + ": cannot write");
}

void run_eval(const EvalArgs& a) {
  const auto loaded = wm::load_world_model(a.checkpoint);
  const fs::path out = a.out.empty() ? fs::path(a.checkpoint).parent_path() : fs::path(a.out);
  fs::create_directories(out.empty() ? fs::path(".") : out);
  const ParallelConfig par{a.threads, 0};
  wm::GameSource source(loaded.config.ops, loaded.config.data_dir, loaded.config.max_game_steps,
                        a.threads);
  const auto t0 = std::chrono::steady_clock::now();
  const auto pe = wm::evaluate_planner(*loaded.model, loaded.params.data(), source, a.games,
                                       2'000'000'000ull + a.seed, a.depth, par);
  std::printf(
      "planner: %lld/%lld games reached the goal within the plan (%.3f), mean plan %.2f steps, "
      "%.0f plans/s\n",
      static_cast<long long>(pe.successes), static_cast<long long>(pe.games), pe.success_rate(),
      pe.mean_plan_length, pe.games / std::max(1e-9, pe.seconds_planning));
  json result = {{"ops", loaded.config.ops},
                 {"game", game_name(loaded.config.ops)},
                 {"h_max", loaded.config.h_max},
                 {"samples", loaded.meta.value("samples", 0)},
                 {"train_seconds", loaded.meta.value("train_seconds", 0.0)},
                 {"games", pe.games},
                 {"success", pe.success_rate()},
                 {"mean_plan_length", pe.mean_plan_length},
                 {"depth", a.depth}};
  if (a.nmi_sequences > 0) {
    wm::KMeansConfig kc;
    kc.restarts = a.restarts;
    kc.max_iterations = a.iterations;
    kc.seed = a.seed;
    const auto norm = a.norm == "arithmetic" ? wm::NmiNorm::Arithmetic : wm::NmiNorm::Geometric;
    if (a.norm != "arithmetic" && a.norm != "geometric")
      throw InvalidArgument("--norm '" + a.norm + "', expected geometric or arithmetic");
    const auto ne = wm::evaluate_nmi(*loaded.model, loaded.params.data(), source, a.nmi_sequences,
                                     a.nmi_steps, kc, norm, a.seed, par);
    std::ofstream csv(out / "nmi.csv");
    csv << "step,nmi\n";
    std::printf("NMI by simulated step:");
    for (std::size_t j = 0; j < ne.nmi.size(); ++j) {
      csv << j << ',' << ne.nmi[j] << '\n';
      std::printf(" %zu:%.3f", j, ne.nmi[j]);
    }
    std::printf("\n");
    result["nmi"] = ne.nmi;
    result["nmi_sequences"] = a.nmi_sequences;
    result["kmeans_restarts"] = a.restarts;
    result["nmi_norm"] = a.norm;
    wm::write_pca_png((out / "pca.png").string(), ne);
  }
  result["eval_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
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

// Collects <runs>/*/eval.json into CSVs and plots beside the author's numbers.
void run_report(const std::string& runs, const std::string& out_dir) {
  std::vector<json> evals;
  for (const auto& entry : fs::directory_iterator(runs)) {
    const auto p = entry.path() / "eval.json";
    if (!fs::exists(p)) continue;
    std::ifstream f(p);
    evals.push_back(json::parse(f));
  }
  if (evals.empty()) throw FileError(runs + ": no */eval.json found");
  const fs::path out = out_dir.empty() ? fs::path(runs) : fs::path(out_dir);
  fs::create_directories(out);
  std::ofstream csv(out / "success.csv");
  csv << "game,h_max,success,games,samples,train_seconds,author\n";
  LinePlot sp;
  sp.title = "BFS planner success (depth 5) by training h_max";
  sp.x_label = "h_max";
  sp.y_label = "success over games";
  std::map<std::string, PlotSeries> ours;
  const char* colors[] = {"#1f77b4", "#d62728"};
  for (const auto& e : evals) {
    const std::string g = e.value("game", std::string("?"));
    const auto h = e.value("h_max", 0);
    const auto& au = author_success();
    const std::string author = au.count(g) && h >= 1 && h <= static_cast<int>(au.at(g).size())
                                   ? std::to_string(au.at(g)[h - 1])
                                   : "";
    csv << g << ',' << h << ',' << e.value("success", 0.0) << ',' << e.value("games", 0) << ','
        << e.value("samples", 0) << ',' << e.value("train_seconds", 0.0) << ',' << author << '\n';
    auto& s = ours[g];
    s.name = g + " (shoal)";
    s.x.push_back(h);
    s.y.push_back(e.value("success", 0.0));
  }
  int ci = 0;
  for (auto& [g, s] : ours) {
    // Points sorted by h_max.
    std::vector<std::pair<double, double>> pts;
    for (std::size_t i = 0; i < s.x.size(); ++i) pts.emplace_back(s.x[i], s.y[i]);
    std::sort(pts.begin(), pts.end());
    s.x.clear();
    s.y.clear();
    for (auto [x, y] : pts) s.x.push_back(x), s.y.push_back(y);
    s.color = colors[ci++ % 2];
    sp.series.push_back(s);
  }
  ci = 0;
  for (const auto& [g, v] : author_success()) {
    PlotSeries s;
    s.name = g + " (author)";
    for (std::size_t i = 0; i < v.size(); ++i) s.x.push_back(i + 1), s.y.push_back(v[i]);
    s.dashed = true;
    s.color = colors[ci++ % 2];
    sp.series.push_back(s);
  }
  write_svg((out / "success.svg").string(), sp);

  std::ofstream ncsv(out / "nmi_by_step.csv");
  ncsv << "game,h_max,step,nmi\n";
  LinePlot np;
  np.title = "NMI of k-means clusters vs true digit, by simulated step";
  np.x_label = "simulated step";
  np.y_label = "NMI (geometric)";
  const char* pal[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                       "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  int k = 0;
  for (const auto& e : evals) {
    if (!e.contains("nmi")) continue;
    PlotSeries s;
    s.name = e.value("game", std::string("?")) + " h_max=" + std::to_string(e.value("h_max", 0));
    const auto nmi = e["nmi"].get<std::vector<double>>();
    for (std::size_t j = 0; j < nmi.size(); ++j) {
      s.x.push_back(j);
      s.y.push_back(nmi[j]);
      ncsv << e.value("game", std::string("?")) << ',' << e.value("h_max", 0) << ',' << j << ','
           << nmi[j] << '\n';
    }
    s.color = pal[k++ % 8];
    np.series.push_back(s);
  }
  // The author's complex-game NMI at steps 0-3 (SPEC §3.3).
  const std::pair<const char*, std::vector<double>> author_nmi[] = {
      {"complex h=3 (author)", {.826, .306, .120, .076}},
      {"complex h=8 (author)", {.804, .363, .212, .369}}};
  for (const auto& [name, v] : author_nmi) {
    PlotSeries s;
    s.name = name;
    for (std::size_t j = 0; j < v.size(); ++j) s.x.push_back(j), s.y.push_back(v[j]);
    s.dashed = true;
    s.color = pal[k++ % 8];
    np.series.push_back(s);
  }
  if (!np.series.empty()) write_svg((out / "nmi.svg").string(), np);
  std::printf("wrote %s/{success.csv,success.svg,nmi_by_step.csv,nmi.svg}\n", out.string().c_str());
}

void run_bench(const std::vector<int>& threads, int64_t batch, int64_t steps, int64_t games,
               double seconds, int reps) {
  // frac: the kernel's GFLOP/s over the GEMM's in the same run (FLOPs counted from the shapes).
  std::printf("%7s %10s %14s %9s %7s %9s %9s %7s %10s %9s %7s %10s %9s %7s\n", "threads",
              "gemm GF/s", "transitions/s", "GF/s", "frac", "plans/s", "GF/s", "frac",
              "encodes/s", "GF/s", "frac", "enc f+b/s", "GF/s", "frac");
  for (int t : threads) {
    const auto r = wm::bench_kernels(t, batch, steps, games, seconds, reps);
    const double g = r.gemm_gflops;
    std::printf(
        "%7d %10.1f %14.4g %9.1f %7.3f %9.1f %9.1f %7.3f %10.4g %9.1f %7.3f %10.4g %9.1f %7.3f\n",
        t, g, r.transitions_per_s, r.rollout_gflops, r.rollout_gflops / g, r.plans_per_s,
        r.plan_gflops, r.plan_gflops / g, r.encodes_per_s, r.encode_gflops, r.encode_gflops / g,
        r.encoder_train_per_s, r.encoder_train_gflops, r.encoder_train_gflops / g);
    std::fflush(stdout);
  }
}

}  // namespace

void add_worldmodel_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("worldmodel", "Seed 000's reward-prediction world model");
  cmd->require_subcommand(1);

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
  e->add_option("--seed", ea->seed, "Evaluation seed")->capture_default_str();
  e->callback([ea] { run_eval(*ea); });

  auto runs = std::make_shared<std::string>("worldmodel_runs");
  auto rout = std::make_shared<std::string>();
  auto* r = cmd->add_subcommand("report", "Collect */eval.json into CSVs and plots");
  r->add_option("--runs", *runs, "Directory of run directories")->capture_default_str();
  r->add_option("--out", *rout, "Output directory (default: --runs)");
  r->callback([runs, rout] { run_report(*runs, *rout); });

  auto sa = std::make_shared<TrainArgs>();
  auto sdir = std::make_shared<std::string>("worldmodel_runs");
  auto sgames =
      std::make_shared<std::vector<std::string>>(std::vector<std::string>{"linear4", "complex"});
  auto* s =
      cmd->add_subcommand("sweep", "Train and evaluate every h_max (linear 1-6, complex 1-8)");
  s->add_option("--runs", *sdir, "Directory for the run directories")->capture_default_str();
  s->add_option("--games", *sgames, "Games to sweep")->capture_default_str();
  s->add_option("--config", sa->config, "Learner config as JSON for every run");
  s->add_option("--time-budget", sa->time_budget, "Seconds of training per run");
  s->add_option("--samples", sa->samples, "Subsequences per run");
  s->add_option("--threads", sa->threads, "Threads")->capture_default_str();
  s->callback([sa, sdir, sgames] {
    for (const auto& g : *sgames) {
      const int64_t top = game_name(g) == "linear" ? 6 : 8;
      for (int64_t h = 1; h <= top; ++h) {
        TrainArgs a = *sa;
        a.ops = g;
        a.h_max = h;
        const std::string out =
            (fs::path(*sdir) / (game_name(g) + "_h" + std::to_string(h))).string();
        run_train(a, out);
        EvalArgs e;
        e.checkpoint = (fs::path(out) / "model.ckpt").string();
        e.threads = a.threads;
        run_eval(e);
      }
    }
    run_report(*sdir, "");
  });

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

}  // namespace shoal::cli
