#include "sweep/a3c_runner.h"

#include <array>
#include <cstdio>
#include <filesystem>

#include "batch_envs/config.h"
#include "core/error.h"
#include "learners/a3c/evaluate.h"
#include "learners/a3c/experiment.h"
#include "learners/a3c/report.h"
#include "sweep/build_id.h"
#include "sweep/grid.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
const char* const kPretrain = "a3c_pretrain";
const char* const kFinetune = "a3c_finetune";
// Fine-tuning streams differ from the pre-training ones of the same sweep seed.
constexpr std::uint64_t kFinetuneSalt = 0xF1E7u;
constexpr std::uint64_t kSeedMask = kA3cSeedMask;
constexpr std::uint64_t kEvalSeed = kA3cEvalSeed;

// Keys of `config` that the run sets itself.
void check_config(const char* kind, const json& p) {
  const json& c = p.at("config");
  for (const char* key : {"seed", "max_steps"})
    if (c.contains(key))
      throw ConfigError(std::string(kind) + ": config key 'config." + key +
                        "' is set by the run (the sweep seed, 'steps'), not by 'config'");
  if (c.contains("env"))
    for (const char* key : {"maps", "rpp", "spr", "fm"})
      if (c["env"].is_object() && c["env"].contains(key))
        throw ConfigError(std::string(kind) + ": config key 'config.env." + key +
                          "' is set by the run (maps / variant / target), not by 'config'");
}

void check_common(const char* kind, const json& p) {
  check_config(kind, p);
  config_int(kind, p, "steps", 1, std::int64_t{1} << 50);
  const double th = config_double(kind, p, "threshold");
  if (!(th > 0 && th <= 1))
    throw ConfigError(std::string(kind) + ": config key 'threshold' = " + std::to_string(th) +
                      " must be in (0, 1]");
  config_int(kind, p, "eval_episodes", 1, 1 << 20);
  config_int(kind, p, "curve_points", 1, 100000);
  config_int(kind, p, "checkpoint_every", -1, std::int64_t{1} << 50);
}

// The variant's switches: rpp, spr (RPP+SPR) or fm (RPP+SPR+FM).
std::array<bool, 3> variant_switches(const std::string& v) {
  if (v == "rpp") return {true, false, false};
  if (v == "spr") return {true, true, false};
  if (v == "fm") return {true, true, true};
  throw ConfigError(std::string(kPretrain) + ": config key 'variant' = \"" + v +
                    "\", expected \"rpp\", \"spr\" (RPP+SPR) or \"fm\" (RPP+SPR+FM)");
}

std::string arm_label(const std::string& category, const std::string& variant) {
  const std::string v = variant == "rpp" ? "RPP" : variant == "spr" ? "+SPR" : "+FM";
  return category == "ladder" ? v : category + " " + v;
}

std::vector<std::string> pretrain_maps(const json& p) {
  const auto maps = p.at("maps").get<std::vector<std::string>>();
  if (!maps.empty()) return maps;
  const std::string category = config_string(kPretrain, p, "category");
  if (category != "ladder" && category != "fire")
    throw ConfigError(std::string(kPretrain) + ": config key 'category' = \"" + category +
                      "\", expected \"ladder\" or \"fire\" (or give 'maps')");
  return a3c::concept_maps(category);
}

json pretrain_config(const json& p, std::uint64_t seed) {
  const auto sw = variant_switches(config_string(kPretrain, p, "variant"));
  return a3c::run_config(config_string(kPretrain, p, "preset"), p.at("config"), pretrain_maps(p),
                         sw[0], sw[1], sw[2], seed);
}

json finetune_config(const json& p, std::uint64_t seed) {
  return a3c::run_config(config_string(kFinetune, p, "preset"), p.at("config"),
                         {config_string(kFinetune, p, "target")}, false, false, false, seed);
}

// Files of a run inside the sweep's folder ("" outside a sweep).
struct RunFiles {
  std::string dir, resume, final_params, log, final_rel;
};
RunFiles run_files(const RunContext& ctx) {
  RunFiles f;
  if (ctx.out_dir.empty() || ctx.run_id.empty()) return f;
  f.dir = (fs::path(ctx.out_dir) / "artifacts" / ctx.run_id).string();
  fs::create_directories(f.dir);
  fs::create_directories(fs::path(ctx.out_dir) / "logs");
  f.resume = f.dir + "/resume.ckpt";
  f.final_params = f.dir + "/final.ckpt";
  f.final_rel = "artifacts/" + ctx.run_id + "/final.ckpt";
  f.log = (fs::path(ctx.out_dir) / "logs" / (ctx.run_id + ".jsonl")).string();
  return f;
}

a3c::RunSpec run_spec(const char* kind, const json& p, const json& config, const RunFiles& f) {
  a3c::RunSpec s;
  s.config = config;
  s.max_steps = config_int(kind, p, "steps", 1, std::int64_t{1} << 50);
  s.threshold = config_double(kind, p, "threshold");
  s.curve_points = config_int(kind, p, "curve_points", 1, 100000);
  // 0: a tenth of the cap; -1: never.
  const auto every = config_int(kind, p, "checkpoint_every", -1, std::int64_t{1} << 50);
  s.checkpoint_every =
      every == 0 ? std::max<std::int64_t>(1, s.max_steps / 10) : std::max<std::int64_t>(0, every);
  s.resume_path = f.resume;
  // Kept until the record is made: a run killed in its evaluation does not train again.
  s.keep_final_checkpoint = true;
  s.final_params = f.final_params;
  s.log_path = f.log;
  return s;
}

// Metrics and timing shared by both kinds.
void describe_run(const a3c::RunResult& r, std::int64_t cap, const json& config, RunOutput& out) {
  auto& m = out.metrics;
  m["converged"] = r.converged_at >= 0;
  m["steps_to_threshold"] = r.converged_at >= 0 ? json(r.converged_at) : json(nullptr);
  m["censored_at"] = r.converged_at >= 0 ? json(nullptr) : json(cap);
  m["steps"] = r.steps;
  m["episodes"] = r.episodes;
  m["updates"] = r.updates;
  m["final_success"] = r.final_success;
  // The trained parameters' bits: a deterministic run redone elsewhere must give the same hash.
  m["params_hash"] = stable_hash(
      std::string(reinterpret_cast<const char*>(r.params.data()), r.params.size() * sizeof(float)));
  m["curve"] = {{"steps", r.curve_steps}, {"success", r.curve_success}};
  m["config"] = config;
  out.timing["train_seconds"] = r.seconds;
  out.timing["steps_per_s"] = r.steps_per_s;
  out.timing["resumed"] = r.resumed;  // the build's commit is added by execute_run
}

void validate_pretrain(const json& p) {
  check_common(kPretrain, p);
  a3c::parse_a3c_config(pretrain_config(p, 0));  // the A3C config's own checks
}

// An expert that cannot be trained again bit for bit (several workers) is kept beside the
// records, in <store>/experts/, which is committed: its fine-tunings can then start from it on
// another machine. It is copied under a temporary name first, so a kill never leaves a
// truncated expert.
std::string kept_expert_rel(const std::string& run_id) { return "experts/" + run_id + ".ckpt"; }

void keep_expert(const RunContext& ctx, const std::string& final_params) {
  const fs::path dest = fs::path(ctx.out_dir) / kept_expert_rel(ctx.run_id);
  fs::create_directories(dest.parent_path());
  fs::path tmp = dest;
  tmp += ".tmp";
  fs::copy_file(final_params, tmp, fs::copy_options::overwrite_existing);
  fs::rename(tmp, dest);
}

RunOutput run_pretrain(const json& p, std::uint64_t seed, const RunContext& ctx) {
  validate_pretrain(p);
  const json config = pretrain_config(p, mix_seed(seed) & kSeedMask);
  const RunFiles f = run_files(ctx);
  a3c::RunSpec spec = run_spec(kPretrain, p, config, f);
  spec.stop_at_threshold = false;  // a fixed pre-training budget
  const a3c::RunResult r = a3c::train_run(spec);
  const a3c::A3cConfig cfg = a3c::parse_a3c_config(config);
  RunOutput out;
  describe_run(r, spec.max_steps, config, out);
  const auto eval = a3c::evaluate_policy(
      cfg, r.params, config_int(kPretrain, p, "eval_episodes", 1, 1 << 20), kEvalSeed + seed);
  auto& m = out.metrics;
  m["pretrain_success"] = eval.success_rate();
  m["arm"] =
      arm_label(config_string(kPretrain, p, "category"), config_string(kPretrain, p, "variant"));
  m["setup"] = config_string(kPretrain, p, "preset");
  m["maps"] = pretrain_maps(p);
  m["checkpoint"] = f.final_rel;
  out.deterministic = cfg.workers == 1;
  if (!out.deterministic && !f.final_params.empty()) {
    keep_expert(ctx, f.final_params);
    m["kept_checkpoint"] = kept_expert_rel(ctx.run_id);
  }
  a3c::finish_run(spec, r);
  return out;
}

// An expert reference, resolved against its pre-training sweep's folder.
struct Expert {
  std::string id, store, checkpoint, arm;
  std::uint64_t seed = 0;
  json record;
};

void check_expert_shape(const json& e) {
  for (const auto& [key, value] : e.items())
    if (key != "store" && key != "params" && key != "seed" && key != "arm")
      throw ConfigError(std::string(kFinetune) + ": config key 'expert." + key +
                        "' is unknown; valid keys: store, params, seed, arm ({} = the baseline)");
  if (e.empty()) return;
  if (!e.contains("store") || !e["store"].is_string())
    throw ConfigError(std::string(kFinetune) +
                      ": config key 'expert.store' must be the pre-training sweep's folder");
  if (!e.contains("params") || !e["params"].is_object())
    throw ConfigError(std::string(kFinetune) +
                      ": config key 'expert.params' must be the pre-training run's parameters");
  if (e.contains("seed") && !e["seed"].is_number_unsigned())
    throw ConfigError(std::string(kFinetune) + ": config key 'expert.seed' = " + e["seed"].dump() +
                      " must be a non-negative integer");
  if (e.contains("arm") && !e["arm"].is_string())
    throw ConfigError(std::string(kFinetune) + ": config key 'expert.arm' must be a string");
}

// The pre-training run's parameters and seed that an expert reference names.
std::pair<json, std::uint64_t> expert_run(const json& p, std::uint64_t seed) {
  const json& e = p.at("expert");
  json params = e.at("params");
  // The observation setup is the fine-tuning run's own unless the reference names one.
  if (!params.contains("preset"))
    params["preset"] = p.value("preset", std::string("symbolic,fast"));
  return {params, e.value("seed", seed)};
}

// Artifact folders stay on the machine that trained them (docs/results/**/artifacts/ is not
// committed). A non-deterministic expert was kept in <store>/experts/ (keep_expert). A
// deterministic one (one worker) is trained again from its record's parameters and seed into its
// own artifact folder, and its parameters' hash must be the record's: another build or CPU that
// rounds differently is an error, not a silently different expert. A record of a build that
// cannot be rebuilt (a dirty tree, sweep/build_id.h) is refused at once, before hours of
// training that another build could not match.
void redo_expert(const Expert& x, const json& params, const std::string& record,
                 const RunContext& ctx) {
  const json& m = x.record.at("metrics");
  if (!redoable_by(x.record, build_commit()) || !m.contains("params_hash"))
    throw FileError("expert checkpoint not found: " + x.checkpoint + " nor " +
                    (fs::path(x.store) / kept_expert_rel(x.id)).string() + " (record " + record +
                    " exists but " +
                    (m.contains("params_hash") ? not_redoable_reason(x.record, build_commit())
                                               : std::string("it has no params_hash")) +
                    ", so it cannot be redone; copy the pre-training sweep's artifacts/ or "
                    "experts/ folder with its runs/, or delete the record to train a new expert)");
  std::fprintf(stderr, "[a3c] expert checkpoint %s absent: training run %s again\n",
               x.checkpoint.c_str(), x.id.c_str());
  RunContext c = ctx;
  c.out_dir = x.store;
  c.run_id = x.id;
  const RunOutput again =
      run_pretrain(merge_config(kPretrain, a3c_pretrain_runner().defaults, params), x.seed, c);
  if (again.metrics.at("params_hash") != m.at("params_hash"))
    throw FileError("expert " + x.id + " trained again gives parameters " +
                    again.metrics.at("params_hash").dump() + ", its record " + record + " says " +
                    m.at("params_hash").dump() +
                    " (another build or CPU?); copy the original artifacts/ folder instead");
}

Expert find_expert(const json& p, std::uint64_t seed, const RunContext& ctx) {
  const json& e = p.at("expert");
  Expert x;
  x.store = e.at("store").get<std::string>();
  const auto [params, expert_seed] = expert_run(p, seed);
  x.seed = expert_seed;
  x.id = run_id(kPretrain, params, x.seed);
  const std::string record = (fs::path(x.store) / "runs" / (x.id + ".json")).string();
  if (!fs::exists(record))
    throw FileError("expert not found: " + record + " (the " + kPretrain + " run of params " +
                    params.dump() + ", seed " + std::to_string(x.seed) +
                    ") does not exist; run its pre-training sweep into " + x.store + " first");
  x.record = read_json_file(record);
  x.checkpoint = (fs::path(x.store) / "artifacts" / x.id / "final.ckpt").string();
  const std::string kept = (fs::path(x.store) / kept_expert_rel(x.id)).string();
  if (!fs::exists(x.checkpoint) && fs::exists(kept)) x.checkpoint = kept;
  if (!fs::exists(x.checkpoint)) redo_expert(x, params, record, ctx);
  x.arm = e.value("arm", x.record.at("metrics").value("arm", std::string("expert")));
  return x;
}

void validate_finetune(const json& p) {
  check_common(kFinetune, p);
  check_expert_shape(p.at("expert"));
  a3c::parse_a3c_config(finetune_config(p, 0));
}

RunOutput run_finetune(const json& p, std::uint64_t seed, const RunContext& ctx) {
  validate_finetune(p);
  const bool baseline = p.at("expert").empty();
  const Expert expert = baseline ? Expert{} : find_expert(p, seed, ctx);
  const json config = finetune_config(p, (mix_seed(seed) ^ kFinetuneSalt) & kSeedMask);
  const RunFiles f = run_files(ctx);
  a3c::RunSpec spec = run_spec(kFinetune, p, config, f);
  spec.init_params = expert.checkpoint;
  const a3c::RunResult r = a3c::train_run(spec);
  const a3c::A3cConfig cfg = a3c::parse_a3c_config(config);
  RunOutput out;
  describe_run(r, spec.max_steps, config, out);
  auto& m = out.metrics;
  m["eval_success"] =
      a3c::evaluate_policy(cfg, r.params, config_int(kFinetune, p, "eval_episodes", 1, 1 << 20),
                           kEvalSeed + seed)
          .success_rate();
  m["arm"] = baseline ? std::string("baseline") : expert.arm;
  m["setup"] = config_string(kFinetune, p, "preset");
  m["target"] = config_string(kFinetune, p, "target");
  m["checkpoint"] = f.final_rel;
  out.deterministic = cfg.workers == 1;
  if (baseline) {
    m["expert"] = nullptr;
  } else {
    const json& em = expert.record.at("metrics");
    const double success = em.at("pretrain_success").get<double>();
    m["expert"] = {{"id", expert.id},
                   {"seed", expert.seed},
                   {"checkpoint", expert.checkpoint},
                   {"pretrain_success", success},
                   {"failed", success < spec.threshold}};
    // A fine-tuning is redone only from an expert that can be redone too.
    out.deterministic = out.deterministic && redoable_by(expert.record, build_commit());
  }
  a3c::finish_run(spec, r);
  return out;
}

json common_defaults() {
  return {{"preset", "symbolic,fast"}, {"config", json::object()}, {"steps", 500000},
          {"threshold", 0.8},          {"eval_episodes", 200},     {"curve_points", 100},
          {"checkpoint_every", 0}};
}

}  // namespace

std::string a3c_expert_run_id(const json& params, std::uint64_t seed) {
  if (!params.contains("expert") || params["expert"].empty()) return "";
  check_expert_shape(params["expert"]);
  const auto [p, s] = expert_run(params, seed);
  return run_id(kPretrain, p, s);
}

RunnerKind a3c_pretrain_runner() {
  json d = common_defaults();
  d["steps"] = 200000;
  d["category"] = "ladder";
  d["variant"] = "rpp";
  d["maps"] = json::array();
  RunnerKind k{"A3C + ICM expert pre-training on a category's concept maps (docs/a3c.md)", d,
               run_pretrain, validate_pretrain, a3c::write_pretrain_report};
  k.deterministic = false;
  return k;
}

RunnerKind a3c_finetune_runner() {
  json d = common_defaults();
  d["target"] = "monster_kong/target.csv";
  d["expert"] = json::object();
  RunnerKind k{"A3C + ICM on the target map from an expert or from scratch (docs/a3c.md)", d,
               run_finetune, validate_finetune, a3c::write_finetune_report};
  k.deterministic = false;
  return k;
}

}  // namespace shoal::sweep
