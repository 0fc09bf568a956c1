#include "sweep/nexting_runner.h"

#include <chrono>

#include "batch_envs/config.h"
#include "core/error.h"
#include "learners/nexting/fish_experiment.h"

namespace shoal::sweep {
namespace {

const char* const kKind = "nexting";

// The report's learners, or those of them named in `names`.
std::vector<FishMethod> pick_methods(const nlohmann::json& names) {
  auto all = seed_fish_methods();
  if (names.empty()) return all;
  std::vector<FishMethod> picked;
  for (const auto& n : names) {
    bool found = false;
    for (const auto& m : all)
      if (n.is_string() && m.name == n.get<std::string>()) {
        picked.push_back(m);
        found = true;
      }
    if (!found) {
      std::string valid;
      for (const auto& m : all) valid += (valid.empty() ? "" : ", ") + m.name;
      throw ConfigError(std::string(kKind) + ": config key 'methods' lists " + n.dump() +
                        "; valid names: " + valid);
    }
  }
  return picked;
}

RunOutput run_nexting(const nlohmann::json& p, uint64_t seed, const RunContext& ctx) {
  FishExperimentConfig c;
  c.methods = pick_methods(p.at("methods"));
  c.repeats = config_int(kKind, p, "repeats", 1, 1 << 20);
  c.trials = static_cast<int32_t>(config_int(kKind, p, "trials", 1, 10000));
  c.seed = mix_seed(seed);
  c.combine = parse_value_combine(config_string(kKind, p, "combine"));
  c.lookahead = parse_value_lookahead(config_string(kKind, p, "lookahead"));
  c.init_noise = static_cast<float>(config_double(kKind, p, "init_noise"));
  c.env_config = p.at("env_config");
  c.parallel = {ctx.threads, 0};

  const auto t0 = std::chrono::steady_clock::now();
  const auto r = run_fish_experiment(c);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  // summary is method-major, trial-minor.
  RunOutput out;
  for (const auto& s : r.summary) {
    auto& m = out.metrics[s.method];
    m["errors_per_trial"].push_back(s.mean_errors);
    if (s.trial == c.trials) {
      m["final_errors"] = s.mean_errors;
      m["final_length"] = s.mean_length;
      m["final_reached_goal"] = s.reached_goal;
    }
  }
  for (auto& [name, m] : out.metrics.items()) {
    double sum = 0;
    for (const auto& e : m["errors_per_trial"]) sum += e.get<double>();
    m["mean_errors"] = sum / c.trials;
  }
  out.timing["fish_per_s"] =
      seconds > 0
          ? static_cast<double>(c.repeats * r.start_cells.size() * c.methods.size()) / seconds
          : 0.0;
  return out;
}

}  // namespace

RunnerKind nexting_runner() {
  return {
      "the fish maze experiment of \"Can Machines Learn like Fish\": nexting vs single-timescale "
      "TD",
      {{"repeats", 2},
       {"trials", 5},
       {"combine", "mean"},
       {"lookahead", "step"},
       {"init_noise", 0.0},
       {"methods", nlohmann::json::array()},
       {"env_config", nlohmann::json::object()}},
      run_nexting};
}

}  // namespace shoal::sweep
