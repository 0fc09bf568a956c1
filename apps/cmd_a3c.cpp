// `shoal a3c train|eval|curriculum|bench`: A3C + ICM on Monster Kong (learners/a3c, docs/a3c.md).
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "io/text_file.h"
#include "learners/a3c/bench.h"
#include "learners/a3c/evaluate.h"
#include "learners/a3c/experiment.h"
#include "learners/a3c/trainer.h"
#include "learners/nn/checkpoint.h"
#include "sweep/grid.h"
#include "sweep/sweep.h"

namespace shoal::cli {
namespace {

struct Common {
  std::string preset = "mlp";
  std::string config;  // JSON text, or @file
};

nlohmann::json config_of(const Common& c) {
  nlohmann::json user = nlohmann::json::object();
  if (!c.config.empty())
    user = parse_json_option("--config",
                             c.config[0] == '@' ? read_text_file(c.config.substr(1)) : c.config);
  return a3c::a3c_preset(c.preset, user);
}

void add_common(CLI::App* cmd, Common& c) {
  cmd->add_option("--preset", c.preset,
                  "Presets, ','-joined: conv (pixels), camera (pixels centred on the player), mlp "
                  "(grid), symbolic or egocentric (the symbolic map centred on the player) "
                  "(network and obs); "
                  "schedule reference (16 workers x 1 env, the reference A3C-ICM), fast or sync "
                  "(fast on one worker, deterministic). "
                  "E.g. symbolic,reference; see docs/a3c.md")
      ->capture_default_str();
  cmd->add_option("--config", c.config, "A3C config overrides as JSON (or @file); see docs/a3c.md");
}

struct TrainArgs {
  Common common;
  std::int64_t steps = 100000;
  std::string log = "a3c_train.jsonl", checkpoint, resume, heatmap;
  std::int64_t eval = 0;
  bool quiet = false;
};

void run_train(const TrainArgs& a) {
  a3c::Trainer t(a3c::parse_a3c_config(config_of(a.common)));
  if (!a.resume.empty()) t.load(a.resume);
  std::ofstream log;
  if (!a.log.empty()) {
    log.open(a.log, std::ios::app);
    if (!log) throw FileError(a.log + ": cannot write the training log");
  }
  t.train(
      a.steps, 2.0,
      [&](const a3c::TrainProgress& p) {
        if (log) log << a3c::to_json(p).dump() << '\n';
      },
      !a.quiet);
  if (!a.checkpoint.empty()) t.save(a.checkpoint);
  if (a.eval > 0) {
    const auto e = a3c::evaluate_policy(t.config(), t.params(), a.eval, 12345);
    std::printf("evaluation (sampled policy): %lld/%lld episodes won (%.3f), mean length %.1f\n",
                static_cast<long long>(e.successes), static_cast<long long>(e.episodes),
                e.success_rate(), e.mean_length);
  }
  if (!a.heatmap.empty())
    a3c::write_heat_map_png(a.heatmap, a3c::action_heat_map(t.config(), t.params()));
}

struct CurriculumArgs {
  std::string preset = "mlp";
  std::string config;  // JSON text, or @file
  std::string category = "ladder", variant = "rpp", target = "monster_kong/target.csv";
  std::string out = "a3c_curriculum";
  int seeds = 5;
  std::uint64_t first_seed = 1;
  std::int64_t pretrain_steps = 200000, max_steps = 500000, eval_episodes = 200;
  bool progress = false;
};

// The experiment as two sweeps (sweep/a3c_runner.h): the expert pre-trainings into <out>/pretrain,
// then the baseline and the fine-tunings from those experts into <out>/finetune.
void run_curriculum_cmd(const CurriculumArgs& a) {
  nlohmann::json user = nlohmann::json::object();
  if (!a.config.empty())
    user = parse_json_option("--config",
                             a.config[0] == '@' ? read_text_file(a.config.substr(1)) : a.config);
  const nlohmann::json seeds = {{"count", a.seeds}, {"start", a.first_seed}};
  const nlohmann::json pre_params = {
      {"preset", a.preset},        {"config", user},
      {"category", a.category},    {"variant", a.variant},
      {"steps", a.pretrain_steps}, {"eval_episodes", a.eval_episodes}};
  const std::string pre_out = a.out + "/pretrain", fine_out = a.out + "/finetune";
  sweep::SweepOptions opt;
  opt.progress = a.progress;
  const auto pre = sweep::run_sweep(sweep::parse_sweep_config({{"name", "curriculum_pretrain"},
                                                               {"runner", "a3c_pretrain"},
                                                               {"fixed", pre_params},
                                                               {"seeds", seeds},
                                                               {"out", pre_out},
                                                               {"plots", nlohmann::json::array()}},
                                                              "shoal a3c curriculum"),
                                    opt);
  nlohmann::json expert_params = pre_params;
  const nlohmann::json fine = {
      {"name", "curriculum_finetune"},
      {"runner", "a3c_finetune"},
      {"fixed",
       {{"preset", a.preset},
        {"config", user},
        {"target", a.target},
        {"steps", a.max_steps},
        {"eval_episodes", a.eval_episodes}}},
      {"grid",
       {{"expert", nlohmann::json::array({nlohmann::json::object(),
                                          {{"store", pre_out}, {"params", expert_params}}})}}},
      {"seeds", seeds},
      {"out", fine_out},
      {"plots", nlohmann::json::array()}};
  const auto ft = sweep::run_sweep(sweep::parse_sweep_config(fine, "shoal a3c curriculum"), opt);
  std::printf(
      "pre-training: %s/table1.json; fine-tuning and baseline: %s/table2.json, %s/table2.csv\n",
      pre_out.c_str(), fine_out.c_str(), fine_out.c_str());
  if (pre.failed + ft.failed > 0)
    throw InvalidArgument(std::to_string(pre.failed + ft.failed) +
                          " runs failed (messages above); rerun the same command to retry them");
}

struct BenchArgs {
  double seconds = 5;
  std::string which = "both";
};

void run_bench(const BenchArgs& a) {
  const auto peak = a3c::measure_gemm(1024, 1024, 1024, 2, 1.0);
  const auto conv_gemm = a3c::measure_gemm(32, 288, 121 * 32, 2, 1.0);
  std::printf("GEMM 1024^3, 2 threads: %.1f GFLOP/s; conv-layer GEMM 32x288x3872: %.1f GFLOP/s\n",
              peak.gflops, conv_gemm.gflops);
  auto report = [&](const std::string& name, const nlohmann::json& cfg, int copies = 1) {
    const auto r = copies == 1 ? a3c::measure_training(name, cfg, a.seconds)
                               : a3c::measure_side_by_side(name, cfg, copies, a.seconds);
    std::printf(
        "%-22s %9.0f trained agent-steps/s  %7.2f MFLOP/step  %7.1f GFLOP/s  %.3f of "
        "GEMM peak  (%lld steps, %.1f s)\n",
        name.c_str(), r.steps_per_s, r.flops_per_step / 1e6, r.gflops, r.gflops / peak.gflops,
        static_cast<long long>(r.steps), r.seconds);
    std::fflush(stdout);
  };
  // The schedules the experiments use (docs/a3c.md): conv on pixels batched (2 x 32) and as the
  // reference runs it (16 x 1, the pixel half of the seed-scale sweeps), the small networks in
  // their default "fast" schedule (2 x 8) and as the seed-scale sweeps run them: two one-worker
  // "sync" runs side by side.
  if (a.which != "mlp") {
    report("conv+ICM pixels 2x32", a3c::a3c_preset("conv", {{"workers", 2}}));
    report("conv+ICM pixels 16x1", a3c::a3c_preset("conv,reference", {}));
  }
  if (a.which != "conv") {
    report("symbolic+ICM 2x8", a3c::a3c_preset("symbolic", {}));
    report("symbolic+ICM sync 2x(1x8)", a3c::a3c_preset("symbolic,sync", {}), 2);
    report("mlp+ICM grid 2x8", a3c::a3c_preset("mlp", {}));
  }
}

struct EvalArgs {
  std::string checkpoint;
  std::string config;  // JSON merged into the checkpoint's config (or @file)
  std::int64_t episodes = 200;
  std::uint64_t seed = 3'000'000'000ull;  // the sweeps' evaluation seeds start here
  std::string per_level;                  // CSV of each level's (or map's) episodes and wins
  std::string heatmap;                    // PNG of the action probabilities on the first map
};

// A trained checkpoint (either format) under the evaluation protocol, or another one: the config
// is the checkpoint's own with --config merged in (e.g. {"eval_max_episode_steps": 2000} or
// {"env": {"maps": ["monster_kong/target.csv"]}}).
void run_eval(const EvalArgs& a) {
  const nn::Checkpoint ck = nn::load_checkpoint(a.checkpoint);
  if (!ck.meta.contains("config") || !ck.meta["config"].is_object())
    throw FileError(a.checkpoint + ": not an A3C checkpoint (its meta has no 'config')");
  nlohmann::json config = ck.meta["config"];
  if (!a.config.empty()) {
    const nlohmann::json user = parse_json_option(
        "--config", a.config[0] == '@' ? read_text_file(a.config.substr(1)) : a.config);
    // Maps or levels given here replace the checkpoint's own (a batch plays one or the other).
    if (user.is_object() && user.contains("env") && user["env"].is_object() &&
        config.contains("env") && config["env"].is_object())
      for (const char* key : {"maps", "levels"})
        if (user["env"].contains(key)) {
          config["env"].erase("maps");
          config["env"].erase("levels");
          config["env"].erase("map_weights");
        }
    config.merge_patch(user);
  }
  const a3c::A3cConfig cfg = a3c::parse_a3c_config(config);
  if (a.episodes < 1)
    throw ConfigError("a3c eval: --episodes = " + std::to_string(a.episodes) + " must be >= 1");
  const auto params = a3c::load_params(a.checkpoint, cfg);
  const nlohmann::json env = a3c::eval_env_config(cfg);
  const auto outcomes = a3c::evaluate_episodes(cfg, params, env, a.episodes, a.seed);
  a3c::EvalResult r;
  r.episodes = a.episodes;
  double lengths = 0;
  std::map<std::int32_t, std::pair<std::int64_t, std::int64_t>> groups;
  for (const auto& o : outcomes) {
    r.successes += o.success;
    lengths += static_cast<double>(o.length);
    ++groups[o.group].first;
    groups[o.group].second += o.success;
  }
  r.mean_length = lengths / static_cast<double>(a.episodes);
  if (!a.per_level.empty()) {
    std::ofstream csv(a.per_level);
    csv << (env.contains("levels") ? "level" : "map") << ",episodes,successes\n";
    for (const auto& [g, c] : groups) csv << g << ',' << c.first << ',' << c.second << '\n';
    if (!csv) throw FileError(a.per_level + ": cannot write the per-level CSV");
  }
  if (!a.heatmap.empty()) a3c::write_heat_map_png(a.heatmap, a3c::action_heat_map(cfg, params));
  std::printf(
      "%lld of %lld episodes won (%.3f), mean length %.1f actions; action_repeat %s, "
      "max_episode_steps %s, %s %s\n",
      static_cast<long long>(r.successes), static_cast<long long>(r.episodes), r.success_rate(),
      r.mean_length, env.value("action_repeat", nlohmann::json()).dump().c_str(),
      env.value("max_episode_steps", nlohmann::json()).dump().c_str(),
      env.contains("levels") ? "levels" : "maps",
      env.value(env.contains("levels") ? "levels" : "maps", nlohmann::json()).dump().c_str());
  const a3c::EpisodeEnds ends = a3c::count_ends(outcomes);
  std::printf("ends: %lld won, %lld fire, %lld monster, %lld other losses, %lld time limit\n",
              static_cast<long long>(ends.won), static_cast<long long>(ends.fire),
              static_cast<long long>(ends.monster), static_cast<long long>(ends.lost),
              static_cast<long long>(ends.time_limit));
}

}  // namespace

void add_a3c_command(CLI::App& app) {
  auto* cmd =
      app.add_subcommand("a3c", "A3C + ICM on Monster Kong: train, eval, curriculum, bench");
  cmd->require_subcommand(1);

  auto train = std::make_shared<TrainArgs>();
  auto* t = cmd->add_subcommand("train", "Train one agent (JSONL log, checkpoint, resume)");
  add_common(t, train->common);
  t->add_option("--steps", train->steps, "Total agent steps (including resumed ones)")
      ->capture_default_str();
  t->add_option("--log", train->log, "JSONL training log (appended; '' to skip)")
      ->capture_default_str();
  t->add_option("--checkpoint", train->checkpoint, "Write a checkpoint here at the end");
  t->add_option("--resume", train->resume, "Resume from this checkpoint");
  t->add_option("--eval", train->eval, "Evaluate N episodes of the sampled policy at the end");
  t->add_option("--heatmap", train->heatmap, "Write the action-probability heat map PNG");
  t->add_flag("--quiet", train->quiet, "No progress line");
  t->callback([train] { run_train(*train); });

  auto ev = std::make_shared<EvalArgs>();
  auto* e = cmd->add_subcommand("eval", "Success rate of a checkpoint's sampled policy");
  e->add_option("checkpoint", ev->checkpoint, "Checkpoint (a sweep's final.ckpt or train's)")
      ->required();
  e->add_option("--config", ev->config,
                "JSON merged into the checkpoint's config (or @file), e.g. "
                "{\"eval_max_episode_steps\": 2000}");
  e->add_option("--episodes", ev->episodes, "Episodes (one per env)")->capture_default_str();
  e->add_option("--seed", ev->seed, "Seed of the first episode")->capture_default_str();
  e->add_option("--per-level", ev->per_level,
                "Write each level's (or map's) episodes and successes to this CSV");
  e->add_option("--heatmap", ev->heatmap,
                "Write the action-probability heat map (the player at every free cell of the "
                "first map or level) to this PNG");
  e->callback([ev] { run_eval(*ev); });

  auto cur = std::make_shared<CurriculumArgs>();
  auto* c = cmd->add_subcommand(
      "curriculum",
      "The curriculum experiment: expert (concept maps) vs baseline on the target map, as two "
      "resumable sweeps (a3c_pretrain, a3c_finetune); see docs/a3c.md");
  c->add_option("--preset", cur->preset, "Presets, ','-joined (see train)")->capture_default_str();
  c->add_option("--config", cur->config, "A3C config overrides as JSON (or @file)");
  c->add_option("--category", cur->category, "ladder or fire")->capture_default_str();
  c->add_option("--variant", cur->variant, "rpp, spr (RPP+SPR) or fm (RPP+SPR+FM)")
      ->capture_default_str();
  c->add_option("--target", cur->target, "Target map (shipped name or path)")
      ->capture_default_str();
  c->add_option("--seeds", cur->seeds, "Runs per arm")->capture_default_str();
  c->add_option("--first-seed", cur->first_seed, "Seed of the first run")->capture_default_str();
  c->add_option("--pretrain-steps", cur->pretrain_steps, "Expert pre-training steps")
      ->capture_default_str();
  c->add_option("--max-steps", cur->max_steps, "Cap of a target run (censored there)")
      ->capture_default_str();
  c->add_option("--eval-episodes", cur->eval_episodes, "Episodes of the sampled-policy evaluations")
      ->capture_default_str();
  c->add_option("--out", cur->out, "Output folder (pretrain/ and finetune/ sweep stores)")
      ->capture_default_str();
  c->add_flag("--progress", cur->progress, "Progress line of the sweeps");
  c->callback([cur] { run_curriculum_cmd(*cur); });

  auto bench = std::make_shared<BenchArgs>();
  auto* b = cmd->add_subcommand("bench", "Trained agent-steps/s (conv+ICM, mlp+ICM) vs GEMM peak");
  b->add_option("--seconds", bench->seconds, "Seconds per measurement")->capture_default_str();
  b->add_option("--which", bench->which, "conv, mlp or both")->capture_default_str();
  b->callback([bench] { run_bench(*bench); });
}

}  // namespace shoal::cli
