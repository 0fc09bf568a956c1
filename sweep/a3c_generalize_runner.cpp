#include "sweep/a3c_generalize_runner.h"

#include <filesystem>
#include <fstream>

#include "batch_envs/config.h"
#include "core/error.h"
#include "learners/a3c/experiment.h"
#include "learners/a3c/generalization.h"
#include "learners/a3c/report.h"
#include "sweep/a3c_runner.h"
#include "sweep/grid.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;
const char* const kKind = "a3c_generalize";
constexpr std::uint64_t kSeedMask = kA3cSeedMask;
constexpr std::uint64_t kEvalSeed = kA3cEvalSeed;

json train_levels(const json& p) {
  return {{"family", config_string(kKind, p, "family")},
          {"start", p.at("train_start")},
          {"count", p.at("train_count")}};
}
json test_levels(const json& p) {
  return {{"family", config_string(kKind, p, "family")},
          {"start", p.at("test_start")},
          {"count", p.at("test_count")}};
}

// The validation range of the model selection (select_count > 0).
json select_levels(const json& p) {
  return {{"family", config_string(kKind, p, "family")},
          {"start", p.at("select_start")},
          {"count", p.at("select_count")}};
}

// Throws unless the ranges [a0, a1) and [b0, b1) are disjoint.
void check_disjoint(const char* a, std::int64_t a0, std::int64_t a1, const char* b, std::int64_t b0,
                    std::int64_t b1) {
  if (a0 < b1 && b0 < a1)
    throw ConfigError(std::string(kKind) + ": the " + a + " levels [" + std::to_string(a0) + ", " +
                      std::to_string(a1) + ") overlap the " + b + " levels [" + std::to_string(b0) +
                      ", " + std::to_string(b1) + "); they must be disjoint");
}

// The A3C config: the preset under `config`, the training range as the env's levels.
json run_config(const json& p, std::uint64_t seed) {
  json j = a3c::run_config(config_string(kKind, p, "preset"), p.at("config"), {}, false, false,
                           false, seed);
  j["env"].erase("maps");
  j["env"]["levels"] = train_levels(p);
  return j;
}

// An expert: {} (from scratch) or {"store": folder, "params": {...}, "seed": n} naming the
// a3c_generalize run (e.g. a pre-training on "concepts" levels) whose parameters start this one.
void check_expert(const json& e) {
  if (!e.is_object())
    throw ConfigError(std::string(kKind) + ": config key 'expert' = " + e.dump() +
                      " must be {} or {\"store\": ..., \"params\": {...}}");
  for (const auto& [key, value] : e.items())
    if (key != "store" && key != "params" && key != "seed" && key != "arm")
      throw ConfigError(std::string(kKind) + ": config key 'expert." + key +
                        "' is unknown; valid keys: store, params, seed, arm");
  if (!e.empty() && (!e.contains("store") || !e["store"].is_string() || !e.contains("params") ||
                     !e["params"].is_object()))
    throw ConfigError(std::string(kKind) +
                      ": config key 'expert' needs 'store' (the pre-training sweep's folder) and "
                      "'params' (its run's parameters)");
}

// The expert's checkpoint: the kept copy in <store>/experts/, or its artifacts' final.ckpt.
std::string expert_checkpoint(const json& e, std::uint64_t seed, std::string& id) {
  const auto s = e.value("seed", seed);
  json params = e.at("params");
  id = run_id(kKind, params, s);  // as its sweep wrote them (sweep/grid.h)
  const fs::path store = e.at("store").get<std::string>();
  if (!fs::exists(store / "runs" / (id + ".json")))
    throw FileError("expert not found: " + (store / "runs" / (id + ".json")).string() +
                    " (run its pre-training sweep into " + store.string() + " first)");
  for (const fs::path& c :
       {store / "experts" / (id + ".ckpt"), store / "artifacts" / id / "final.ckpt"})
    if (fs::exists(c)) return c.string();
  throw FileError("expert " + id + " has a record in " + store.string() +
                  " but no checkpoint (experts/" + id + ".ckpt)");
}

void validate(const json& p) {
  const json& c = p.at("config");
  for (const char* key : {"seed", "max_steps"})
    if (c.contains(key))
      throw ConfigError(std::string(kKind) + ": config key 'config." + key +
                        "' is set by the run (the sweep seed, 'steps'), not by 'config'");
  if (c.contains("env") && c["env"].is_object())
    for (const char* key : {"maps", "levels"})
      if (c["env"].contains(key))
        throw ConfigError(std::string(kKind) + ": config key 'config.env." + key +
                          "' is set by the run (family, train_start, train_count)");
  config_int(kKind, p, "steps", 1, std::int64_t{1} << 50);
  config_int(kKind, p, "train_start", 0, (std::int64_t{1} << 31) - 1);
  config_int(kKind, p, "train_count", 0, std::int64_t{1} << 16);  // 0: unlimited
  config_int(kKind, p, "test_start", 0, (std::int64_t{1} << 31) - 1);
  config_int(kKind, p, "test_count", 1, std::int64_t{1} << 16);
  config_int(kKind, p, "eval_episodes", 1, 1 << 20);
  config_int(kKind, p, "probe_episodes", 1, 1 << 20);
  config_int(kKind, p, "probe_every", 0, std::int64_t{1} << 50);
  config_int(kKind, p, "curve_points", 1, 100000);
  config_int(kKind, p, "checkpoint_every", -1, std::int64_t{1} << 50);
  config_int(kKind, p, "select_start", 0, (std::int64_t{1} << 31) - 1);
  config_int(kKind, p, "select_count", 0, std::int64_t{1} << 16);  // 0: no model selection
  const double stop = config_double(kKind, p, "stop_at_test");
  if (!(stop >= 0 && stop <= 1))
    throw ConfigError(std::string(kKind) + ": config key 'stop_at_test' = " + std::to_string(stop) +
                      " must be in [0, 1] (0: train for all 'steps')");
  check_expert(p.at("expert"));
  const auto a0 = p.at("train_start").get<std::int64_t>();
  const auto a1 = p.at("train_count").get<std::int64_t>() == 0
                      ? (std::int64_t{1} << 31)
                      : a0 + p.at("train_count").get<std::int64_t>();
  const auto b0 = p.at("test_start").get<std::int64_t>(),
             b1 = b0 + p.at("test_count").get<std::int64_t>();
  check_disjoint("test", b0, b1, "training", a0, a1);
  if (p.at("select_count").get<std::int64_t>() > 0) {
    if (p.at("probe_every").get<std::int64_t>() <= 0)
      throw ConfigError(std::string(kKind) +
                        ": config key 'select_count' > 0 needs 'probe_every' > 0 (the selection "
                        "scores the parameters at every probe)");
    const auto c0 = p.at("select_start").get<std::int64_t>(),
               c1 = c0 + p.at("select_count").get<std::int64_t>();
    check_disjoint("validation", c0, c1, "training", a0, a1);
    check_disjoint("validation", c0, c1, "test", b0, b1);
  }
  a3c::parse_a3c_config(run_config(p, 0));
}

std::string params_hash(std::span<const float> params) {
  return stable_hash(
      std::string(reinterpret_cast<const char*>(params.data()), params.size() * sizeof(float)));
}

// Every set at both repeats: success per set (with the mean over the shipped maps), and the
// per-level scores appended to `scores`.
json score_sets(const a3c::A3cConfig& cfg, std::span<const float> params,
                const std::vector<a3c::EvalSet>& sets, std::int64_t episodes, std::uint64_t seed,
                std::vector<a3c::SetScore>& scores) {
  json success = json::object();
  double shipped[2] = {0, 0};
  int shipped_maps = 0;
  for (const auto& set : sets) {
    const bool map = set.name.rfind("map:", 0) == 0;
    shipped_maps += map ? 1 : 0;
    for (const std::int32_t repeat : {4, 1}) {
      scores.push_back(a3c::score_set(cfg, params, set, repeat, episodes, kEvalSeed + seed));
      const double v = scores.back().success();
      success[set.name]["r" + std::to_string(repeat)] = v;
      if (map) shipped[repeat == 4 ? 0 : 1] += v;
    }
  }
  success["shipped"] = {{"r4", shipped[0] / shipped_maps}, {"r1", shipped[1] / shipped_maps}};
  return success;
}

double gap_r4(const json& success) {
  return success["train"]["r4"].get<double>() - success["test"]["r4"].get<double>();
}

// Where a run keeps its files in the store ("" everywhere when it runs outside a sweep).
struct RunFiles {
  fs::path store, dir;  // the store and artifacts/<id>
  std::string id;
  bool any() const { return !id.empty(); }
  std::string rel(const std::string& name) const { return "artifacts/" + id + "/" + name; }
};

// Copies an artifact to experts/<id><suffix> (committed beside the records, so that a
// fine-tuning or an evaluation on another machine finds it) and returns its store path.
std::string keep(const RunFiles& f, const std::string& artifact, const std::string& suffix) {
  const fs::path kept = f.store / "experts" / (f.id + suffix);
  fs::create_directories(kept.parent_path());
  fs::copy_file(f.dir / artifact, kept, fs::copy_options::overwrite_existing);
  return "experts/" + f.id + suffix;
}

std::string write_per_level(const RunFiles& f, const std::string& suffix,
                            const std::vector<a3c::SetScore>& scores) {
  const fs::path csv = f.store / "per_level" / (f.id + suffix);
  fs::create_directories(csv.parent_path());
  std::ofstream(csv) << a3c::per_level_csv(scores);
  return "per_level/" + f.id + suffix;
}

a3c::RunSpec run_spec(const json& p, const json& config, const RunFiles& f) {
  a3c::RunSpec spec;
  spec.config = config;
  spec.max_steps = p.at("steps").get<std::int64_t>();
  spec.stop_at_threshold = false;  // a fixed budget
  spec.curve_points = p.at("curve_points").get<std::int64_t>();
  const auto every = p.at("checkpoint_every").get<std::int64_t>();
  spec.checkpoint_every = every == 0 ? std::max<std::int64_t>(1, spec.max_steps / 10)
                                     : std::max<std::int64_t>(0, every);
  spec.probe_every = p.at("probe_every").get<std::int64_t>();
  spec.probe_stop = p.at("stop_at_test").get<double>();
  if (f.any()) {
    fs::create_directories(f.dir);
    fs::create_directories(f.store / "logs");
    spec.resume_path = (f.dir / "resume.ckpt").string();
    // Kept until the record is made: the evaluation of every level set at two repeats takes
    // minutes, and a run killed in it must not train again.
    spec.keep_final_checkpoint = true;
    spec.final_params = (f.dir / "final.ckpt").string();
    spec.log_path = (f.store / "logs" / (f.id + ".jsonl")).string();
    if (p.at("select_count").get<std::int64_t>() > 0)
      spec.selected_params_path = (f.dir / "selected.ckpt").string();
  }
  return spec;
}

RunOutput run(const json& p, std::uint64_t seed, const RunContext& ctx) {
  validate(p);
  const json config = run_config(p, mix_seed(seed) & kSeedMask);
  const a3c::A3cConfig cfg = a3c::parse_a3c_config(config);
  const auto sets = a3c::generalization_sets(train_levels(p), test_levels(p));
  RunFiles f;
  if (!ctx.out_dir.empty() && !ctx.run_id.empty())
    f = {ctx.out_dir, fs::path(ctx.out_dir) / "artifacts" / ctx.run_id, ctx.run_id};
  a3c::RunSpec spec = run_spec(p, config, f);
  // The test curve: success on the test levels at the training repeat. The model selection
  // scores the validation range at the same probes, with its own episode seeds.
  const std::int64_t probe_episodes = p.at("probe_episodes").get<std::int64_t>();
  spec.probe = [&](std::span<const float> params) {
    return a3c::score_set(cfg, params, sets[1], 4, probe_episodes, kEvalSeed + 7 + seed).success();
  };
  const bool selecting = p.at("select_count").get<std::int64_t>() > 0;
  const a3c::EvalSet validation{"validation", {{"levels", select_levels(p)}}};
  if (selecting)
    spec.select = [&](std::span<const float> params) {
      return a3c::score_set(cfg, params, validation, 4, probe_episodes, kEvalSeed + 11 + seed)
          .success();
    };
  std::string expert_id;
  // From an expert, the run is redone elsewhere only from the copy committed in experts/.
  bool expert_committed = true;
  if (!p.at("expert").empty()) {
    spec.init_params = expert_checkpoint(p.at("expert"), seed, expert_id);
    expert_committed = fs::path(spec.init_params).parent_path().filename() == "experts";
  }
  const a3c::RunResult r = a3c::train_run(spec);

  RunOutput out;
  auto& m = out.metrics;
  const std::int64_t episodes = p.at("eval_episodes").get<std::int64_t>();
  std::vector<a3c::SetScore> scores;
  m["success"] = score_sets(cfg, r.params, sets, episodes, seed, scores);
  m["gap_r4"] = gap_r4(m["success"]);
  m["train_levels"] = train_levels(p);
  m["test_levels"] = test_levels(p);
  m["setup"] = config_string(kKind, p, "preset");
  m["steps"] = r.steps;
  m["episodes"] = r.episodes;
  m["final_success"] = r.final_success;
  m["curve"] = {{"steps", r.curve_steps}, {"success", r.curve_success}};
  m["test_curve"] = {{"steps", r.probe_steps}, {"success", r.probe_values}};
  m["params_hash"] = params_hash(r.params);
  m["config"] = config;
  m["checkpoint"] = f.any() ? f.rel("final.ckpt") : std::string();
  m["test_steps_to_threshold"] =
      r.probe_converged_at >= 0 ? json(r.probe_converged_at) : json(nullptr);
  m["censored_at"] =
      spec.probe_stop > 0 && r.probe_converged_at < 0 ? json(spec.max_steps) : json(nullptr);
  m["arm"] = p.at("expert").empty() ? std::string("scratch")
                                    : p.at("expert").value("arm", std::string("expert"));
  m["expert"] = expert_id.empty() ? json(nullptr) : json(expert_id);
  const bool kept = f.any() && p.at("keep_checkpoint").get<bool>();
  if (kept) m["kept_checkpoint"] = keep(f, "final.ckpt", ".ckpt");
  if (f.any()) m["per_level"] = write_per_level(f, ".csv", scores);
  // The selected parameters, scored as the final ones are. The record's headline stays the
  // final parameters; "selected" is what the validation range picked.
  if (selecting) {
    std::vector<a3c::SetScore> sel_scores;
    json& sel = m["selected"];
    sel["steps"] = r.selected_at;
    sel["validation"] = r.selected_value;
    sel["success"] = score_sets(cfg, r.selected_params, sets, episodes, seed, sel_scores);
    sel["gap_r4"] = gap_r4(sel["success"]);
    sel["params_hash"] = params_hash(r.selected_params);
    sel["checkpoint"] = f.any() ? f.rel("selected.ckpt") : std::string();
    if (kept) sel["kept_checkpoint"] = keep(f, "selected.ckpt", ".selected.ckpt");
    if (f.any()) sel["per_level"] = write_per_level(f, ".selected.csv", sel_scores);
    m["validation_levels"] = select_levels(p);
    m["validation_curve"] = {{"steps", r.probe_steps}, {"success", r.select_values}};
  }
  out.timing["train_seconds"] = r.seconds;
  out.timing["steps_per_s"] = r.steps_per_s;
  out.timing["resumed"] = r.resumed;  // the build's commit is added by execute_run
  // One worker is a pure function of the parameters, the seed and the expert's file; a resume
  // continues with the same bits (the checkpoint holds the batch's state, docs/architecture.md).
  out.deterministic = cfg.workers == 1 && expert_committed;
  a3c::finish_run(spec, r);
  return out;
}

}  // namespace

RunnerKind a3c_generalize_runner() {
  const json d = {
      {"preset", "symbolic,sync"}, {"config", json::object()}, {"family", "target"},
      {"train_start", 0},          {"train_count", 16},        {"test_start", 1000000},
      {"test_count", 500},         {"steps", 5000000},         {"eval_episodes", 500},
      {"probe_episodes", 200},     {"probe_every", 500000},    {"curve_points", 100},
      {"checkpoint_every", 0},     {"stop_at_test", 0.0},      {"expert", json::object()},
      {"keep_checkpoint", false},  {"select_start", 0},        {"select_count", 0}};
  RunnerKind k{
      "A3C + ICM on a range of generated Monster Kong levels, scored on unseen ones "
      "(docs/generalization.md)",
      d, run, validate, a3c::write_generalize_report};
  k.deterministic = false;
  return k;
}

}  // namespace shoal::sweep
