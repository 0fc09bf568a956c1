// `shoal nexting fish|bench`: the fish maze experiment of "Can Machines Learn like Fish" and the
// nexting benchmarks.
#include <cstdio>
#include <fstream>
#include <map>
#include <memory>

#include "apps/commands.h"
#include "bench/nexting_bench.h"
#include "core/error.h"
#include "learners/nexting/fish_experiment.h"
#include "learners/nexting/fish_report.h"

namespace shoal::cli {
namespace {

struct FishArgs {
  int64_t repeats = 6;
  int trials = 5;
  uint64_t seed = 1;
  std::string combine = "mean";
  std::string lookahead = "step";
  float init_noise = 0.0f;
  int threads = 2;
  std::string csv = "nexting_fish.csv";
  std::string svg = "nexting_fish.svg";
  std::string config;
};

void run_fish(const FishArgs& a) {
  FishExperimentConfig c;
  c.repeats = a.repeats;
  c.trials = a.trials;
  c.seed = a.seed;
  c.combine = parse_value_combine(a.combine);
  c.lookahead = parse_value_lookahead(a.lookahead);
  c.init_noise = a.init_noise;
  c.parallel = {a.threads, 0};
  if (!a.config.empty()) c.env_config = parse_json_option("--config", a.config);
  const auto r = run_fish_experiment(c);
  std::printf("%-12s %5s %8s %12s %10s %11s %8s\n", "method", "trial", "fish", "mean_errors", "std",
              "mean_steps", "goal");
  for (const auto& s : r.summary)
    std::printf("%-12s %5d %8lld %12.3f %10.3f %11.1f %8.3f\n", s.method.c_str(), s.trial,
                static_cast<long long>(s.num_fish), s.mean_errors, s.std_errors, s.mean_length,
                s.reached_goal);
  if (!a.csv.empty()) write_fish_csv(a.csv, r);
  if (!a.svg.empty())
    write_svg(a.svg, fish_errors_plot(r, "combine " + a.combine + ", lookahead " + a.lookahead));
}

struct NextingBenchArgs {
  std::vector<int64_t> fish{4096, 16384};
  std::vector<int> threads{1, 2};
  std::vector<int64_t> predictions{2160, 6000};
  int64_t features = 6000;
  int32_t active = 457;
  double seconds = 0.3;
  int repetitions = 5;
  bool skip_fish = false, skip_modayil = false;
};

void run_nexting_bench(const NextingBenchArgs& a) {
  if (!a.skip_fish) {
    std::printf("%-14s %8s %7s %14s\n", "fish learning", "fish", "threads", "fish-steps/s");
    for (int64_t f : a.fish)
      for (int t : a.threads) {
        const double r = bench_fish_learning({f, t, a.seconds, a.repetitions});
        std::printf("%-14s %8lld %7d %14.4g\n", "nexting K=6", static_cast<long long>(f), t, r);
        std::fflush(stdout);
      }
  }
  if (!a.skip_modayil) {
    std::printf("%-14s %8s %7s %7s %10s %11s %10s %8s\n", "modayil", "features", "active",
                "threads", "updates/s", "MB/update", "membw GB/s", "bw frac");
    for (int64_t p : a.predictions)
      for (int t : a.threads) {
        const auto r =
            bench_modayil({a.features + 1, a.active + 1, p, t, a.seconds, a.repetitions});
        std::printf("P=%-12lld %8lld %7d %7d %10.1f %11.1f %10.1f %8.3f\n",
                    static_cast<long long>(p), static_cast<long long>(a.features + 1), a.active + 1,
                    t, r.updates_per_s, r.bytes_per_update / 1e6, r.membw_gbs, r.bw_fraction);
        std::fflush(stdout);
      }
  }
}

}  // namespace

void add_nexting_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("nexting", "Multi-timescale TD(lambda): fish experiment, bench");
  cmd->require_subcommand(1);

  auto fish = std::make_shared<FishArgs>();
  auto* f = cmd->add_subcommand(
      "fish",
      "The fish maze protocol of \"Can Machines Learn like Fish\": nexting vs TD(0/1/lambda)");
  f->add_option("--repeats", fish->repeats, "Fish per (method, start state)")
      ->capture_default_str();
  f->add_option("--trials", fish->trials, "Trials (days) per fish")->capture_default_str();
  f->add_option("--seed", fish->seed, "Base seed")->capture_default_str();
  f->add_option("--combine", fish->combine,
                "How K predictions make a value: mean|normalized|longest")
      ->capture_default_str();
  f->add_option("--lookahead", fish->lookahead,
                "Rate a neighbour by step (r + gamma v) or cell (v)")
      ->capture_default_str();
  f->add_option(
       "--init-noise", fish->init_noise,
       "Initial weights uniform in [-x, x] per fish (0: all zero, as the report's theta = 0)")
      ->capture_default_str();
  f->add_option("--threads", fish->threads, "Threads")->capture_default_str();
  f->add_option("--csv", fish->csv, "Per-trial summary CSV ('' to skip)")->capture_default_str();
  f->add_option("--svg", fish->svg, "Curves as SVG ('' to skip)")->capture_default_str();
  f->add_option("--config", fish->config, "FishMaze-v0 config overrides as JSON");
  f->callback([fish] { run_fish(*fish); });

  auto bench = std::make_shared<NextingBenchArgs>();
  auto* b = cmd->add_subcommand("bench", "Fish learning steps/s and Modayil-scale updates/s");
  b->add_option("--fish", bench->fish, "Fish batch size(s)")->capture_default_str();
  b->add_option("--threads", bench->threads, "Thread count(s)")->capture_default_str();
  b->add_option("--predictions", bench->predictions, "Shared-feature prediction count(s)")
      ->capture_default_str();
  b->add_option("--features", bench->features, "Binary sensor features (plus a bias)")
      ->capture_default_str();
  b->add_option("--active", bench->active, "Active sensor features per step (plus the bias)")
      ->capture_default_str();
  b->add_option("--seconds", bench->seconds, "Seconds per repetition")->capture_default_str();
  b->add_option("--repetitions", bench->repetitions, "Repetitions (median reported)")
      ->capture_default_str();
  b->add_flag("--skip-fish", bench->skip_fish, "Only the Modayil-scale runs");
  b->add_flag("--skip-modayil", bench->skip_modayil, "Only the fish runs");
  b->callback([bench] { run_nexting_bench(*bench); });
}

}  // namespace shoal::cli
