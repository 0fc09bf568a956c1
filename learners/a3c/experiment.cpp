#include "learners/a3c/experiment.h"

#include <chrono>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "learners/a3c/model.h"
#include "learners/a3c/trainer.h"
#include "learners/nn/checkpoint.h"

namespace shoal::a3c {
namespace {

// The curve so far and where it stands, kept in the resume checkpoint's `extra`.
nlohmann::json curve_json(const RunResult& r) {
  return {{"curve_steps", r.curve_steps},      {"curve_success", r.curve_success},
          {"probe_steps", r.probe_steps},      {"probe_values", r.probe_values},
          {"select_values", r.select_values},  {"selected_at", r.selected_at},
          {"selected_value", r.selected_value}};
}

// The selected parameters beside a resume checkpoint, named by their probe step: a checkpoint
// names the step it pairs with, and the older file goes only after the newer checkpoint is
// written, so an interruption at any point leaves a checkpoint whose selection exists.
std::string selected_sidecar(const RunSpec& spec, std::int64_t step) {
  return spec.resume_path + ".selected-" + std::to_string(step);
}

void sample_curve(const Trainer& t, RunResult& r) {
  const TrainProgress p = t.progress();
  r.curve_steps.push_back(p.steps);
  r.curve_success.push_back(p.running_success);
}

// One probe now: the probe's score and, with a selection score, the best parameters so far.
void probe_now(const Trainer& t, const RunSpec& spec, RunResult& r) {
  const std::int64_t steps = t.progress().steps;
  r.probe_steps.push_back(steps);
  r.probe_values.push_back(spec.probe(t.params()));
  if (!spec.select) return;
  const double v = spec.select(t.params());
  r.select_values.push_back(v);
  if (r.selected_at < 0 || v > r.selected_value) {
    r.selected_at = steps;
    r.selected_value = v;
    r.selected_params.assign(t.params().begin(), t.params().end());
  }
}

// The probe at step 0 and at the first sample past each multiple of probe_every.
void maybe_probe(const Trainer& t, const RunSpec& spec, RunResult& r) {
  if (!spec.probe || spec.probe_every <= 0) return;
  const std::int64_t steps = t.progress().steps;
  if (!r.probe_steps.empty() && steps / spec.probe_every == r.probe_steps.back() / spec.probe_every)
    return;
  probe_now(t, spec, r);
}

// Resumes from spec.resume_path when it exists, else starts from spec.init_params or scratch.
void start(Trainer& t, const RunSpec& spec, RunResult& r) {
  if (!spec.resume_path.empty() && std::filesystem::exists(spec.resume_path)) {
    const nlohmann::json extra = t.load(spec.resume_path);
    r.curve_steps = extra.at("curve_steps").get<std::vector<std::int64_t>>();
    r.curve_success = extra.at("curve_success").get<std::vector<double>>();
    if (extra.contains("probe_steps")) {
      r.probe_steps = extra.at("probe_steps").get<std::vector<std::int64_t>>();
      r.probe_values = extra.at("probe_values").get<std::vector<double>>();
    }
    // The selection so far, from the parameters saved beside the checkpoint. A checkpoint
    // written without a selection resumes into a run with one as a FileError: the probes
    // before it were not scored, so the selection could not be the same as an uninterrupted
    // run's.
    if (spec.select) {
      if (extra.value("selected_at", std::int64_t{-1}) < 0 && !r.probe_steps.empty())
        throw FileError(spec.resume_path +
                        ": written by a run without model selection; remove "
                        "it to train this run from the start");
      r.select_values = extra.value("select_values", std::vector<double>{});
      r.selected_at = extra.value("selected_at", std::int64_t{-1});
      r.selected_value = extra.value("selected_value", 0.0);
      if (r.selected_at >= 0)
        r.selected_params = load_params(selected_sidecar(spec, r.selected_at), t.config());
    }
    r.resumed = true;
    return;
  }
  if (!spec.init_params.empty()) t.set_params(load_params(spec.init_params, t.config()));
  sample_curve(t, r);  // the curve starts at step 0
  maybe_probe(t, spec, r);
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

nlohmann::json run_config(const std::string& preset, const nlohmann::json& config,
                          const std::vector<std::string>& maps, bool rpp, bool spr, bool fm,
                          std::uint64_t seed) {
  nlohmann::json j = a3c_preset(preset, config);
  j["seed"] = seed;
  nlohmann::json env = j.contains("env") ? j["env"] : nlohmann::json::object();
  env["maps"] = maps;
  env["rpp"] = rpp;
  env["spr"] = spr;
  env["fm"] = fm;
  j["env"] = env;
  return j;
}

void save_params(const std::string& path, const A3cConfig& cfg, std::span<const float> params) {
  nn::Checkpoint ck;
  ck.meta["format"] = "shoal-a3c-params";
  ck.meta["config"] = to_json(cfg);
  const auto model = make_model(cfg);
  nn::add_parameters(ck, "params/", model->layout(), params);
  nn::save_checkpoint(path, ck);
}

std::vector<float> load_params(const std::string& path, const A3cConfig& cfg) {
  const nn::Checkpoint ck = nn::load_checkpoint(path);
  const std::string format = ck.meta.value("format", "");
  if (format != "shoal-a3c-params" && format != "shoal-a3c")
    throw FileError(path + ": not an A3C checkpoint (meta 'format' is \"" + format +
                    "\", expected \"shoal-a3c-params\" or \"shoal-a3c\")");
  const auto model = make_model(cfg);
  std::vector<float> params(static_cast<std::size_t>(model->layout().size()));
  nn::read_parameters(ck, "params/", model->layout(), params, path);
  return params;
}

RunResult train_run(const RunSpec& spec) {
  const A3cConfig cfg = parse_a3c_config(spec.config);
  Trainer t(cfg);
  t.set_success_threshold(spec.threshold);
  RunResult r;
  start(t, spec, r);
  std::ofstream log;
  if (!spec.log_path.empty()) {
    log.open(spec.log_path, std::ios::app);
    if (!log) throw FileError(spec.log_path + ": cannot write the training log");
  }
  const auto write_log = [&](const TrainProgress& p) {
    if (log) log << to_json(p).dump() << '\n' << std::flush;
  };
  const std::int64_t chunk =
      std::max<std::int64_t>(1, spec.max_steps / std::max<std::int64_t>(1, spec.curve_points));
  const double stop = spec.stop_at_threshold ? spec.threshold : 2.0;
  const auto t0 = std::chrono::steady_clock::now();
  const std::int64_t steps0 = t.progress().steps;
  std::int64_t last_checkpoint = steps0;
  std::int64_t sidecar_step = r.selected_at;  // the selection file the last checkpoint names
  // A resume checkpoint of now, with its selection file; the one it replaces goes after it.
  const auto save_checkpoint = [&] {
    if (r.selected_at >= 0 && r.selected_at != sidecar_step)
      save_params(selected_sidecar(spec, r.selected_at), cfg, r.selected_params);
    t.save(spec.resume_path, curve_json(r));
    if (sidecar_step >= 0 && sidecar_step != r.selected_at)
      std::filesystem::remove(selected_sidecar(spec, sidecar_step));
    sidecar_step = r.selected_at;
  };
  for (;;) {
    const TrainProgress p = t.progress();
    if (p.steps >= spec.max_steps || (spec.stop_at_threshold && p.converged_at >= 0)) break;
    if (spec.probe_stop > 0 && !r.probe_values.empty() && r.probe_values.back() >= spec.probe_stop)
      break;
    // Chunk ends on multiples of `chunk`, so a resumed run samples the same steps.
    t.train(std::min(spec.max_steps, (p.steps / chunk + 1) * chunk), stop, write_log,
            spec.progress);
    sample_curve(t, r);
    maybe_probe(t, spec, r);
    const std::int64_t now = t.progress().steps;
    if (spec.checkpoint_every > 0 && !spec.resume_path.empty() &&
        now - last_checkpoint >= spec.checkpoint_every) {
      save_checkpoint();
      last_checkpoint = now;
    }
  }
  if (spec.probe && spec.probe_every > 0 &&
      (r.probe_steps.empty() || r.probe_steps.back() != t.progress().steps))
    probe_now(t, spec, r);
  for (std::size_t k = 0; k < r.probe_values.size() && spec.probe_stop > 0; ++k)
    if (r.probe_values[k] >= spec.probe_stop) {
      r.probe_converged_at = r.probe_steps[k];
      break;
    }
  const TrainProgress p = t.progress();
  r.steps = p.steps;
  r.episodes = p.episodes;
  r.updates = p.updates;
  r.converged_at = p.converged_at;
  r.final_success = p.running_success;
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  r.steps_per_s = r.seconds > 0 ? static_cast<double>(p.steps - steps0) / r.seconds : 0;
  r.params.assign(t.params().begin(), t.params().end());
  if (!spec.final_params.empty()) save_params(spec.final_params, cfg, r.params);
  if (!spec.selected_params_path.empty() && r.selected_at >= 0)
    save_params(spec.selected_params_path, cfg, r.selected_params);
  if (!spec.resume_path.empty() && spec.keep_final_checkpoint && spec.checkpoint_every > 0) {
    // The final state, probes and selection included: started again, the loop above ends at
    // once, the final probe is not repeated, and the result is the same.
    save_checkpoint();
  } else if (!spec.resume_path.empty()) {
    std::filesystem::remove(spec.resume_path);
    if (sidecar_step >= 0) std::filesystem::remove(selected_sidecar(spec, sidecar_step));
  }
  return r;
}

void finish_run(const RunSpec& spec, const RunResult& r) {
  if (spec.resume_path.empty()) return;
  std::filesystem::remove(spec.resume_path);
  if (r.selected_at >= 0) std::filesystem::remove(selected_sidecar(spec, r.selected_at));
}

}  // namespace shoal::a3c
