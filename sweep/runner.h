#pragma once
// Run kinds: what one run of a sweep does. A kind maps (parameters, seed) to metrics.
//
// Adding a kind is one line in the table of runner.cpp, naming a function declared in the
// kind's own header:
//     {"a3c", a3c_runner()},
// where `RunnerKind a3c_runner();` returns its description, its parameter defaults and its
// run function. Defaults play the role of an env's config defaults: a sweep's parameters are
// merged into them (batch_envs/config.h), so an unknown or wrongly typed parameter is an error
// that names the key before anything runs.

#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace shoal::sweep {

// How a run executes; nothing here may change its metrics.
struct RunContext {
  int threads = 1;  // engine threads (ParallelConfig::threads); results do not depend on them
  // The sweep's output folder and the run's id: a run may keep files of its own (checkpoints,
  // logs, artifacts) under <out_dir>/artifacts/<run_id>/ and <out_dir>/logs/. Empty when the
  // run is executed outside a sweep (then it keeps none).
  std::string out_dir, run_id;
};

// What a run reports. `metrics` must be a pure function of (parameters, seed) for a
// deterministic kind: they are what a rerun, a resumed sweep or an MPI sweep reproduces exactly.
// Anything that depends on the machine or the clock (steps/s) goes in `timing`. A kind that is
// not deterministic (RunnerKind::deterministic false) says per run whether this one was
// (`deterministic`, e.g. a one-worker A3C run is); its record carries the flag.
struct RunOutput {
  nlohmann::json metrics = nlohmann::json::object();
  nlohmann::json timing = nlohmann::json::object();
  bool deterministic = true;
};

// Called with the sweep's parameters merged into the kind's defaults.
using RunFunction =
    std::function<RunOutput(const nlohmann::json& params, uint64_t seed, const RunContext&)>;

// Optional: checks the values of one configuration's parameters (merged into the defaults)
// before anything runs; throws ConfigError naming the key.
using ValidateFunction = std::function<void(const nlohmann::json& params)>;
// Optional: writes the kind's own summary files into the output folder from the stored records
// (in run order) after every sweep; returns their paths.
using ReportFunction = std::function<std::vector<std::string>(
    const std::string& out_dir, const std::vector<nlohmann::json>& records)>;

struct RunnerKind {
  std::string description;
  nlohmann::json defaults = nlohmann::json::object();
  RunFunction run;
  ValidateFunction validate;
  ReportFunction report;
  // false: the metrics may depend on thread timing (e.g. Hogwild A3C with several workers), so a
  // rerun of a deleted record gives other values. Every record of such a kind has a
  // "deterministic" field (RunOutput::deterministic); a stored record is reused, never rerun.
  bool deterministic = true;
};

// The kind registered as `kind`; ConfigError listing the registered kinds when there is none.
const RunnerKind& find_runner(const std::string& kind);

// Registered kinds, sorted.
std::vector<std::string> registered_runners();

// Adds a kind at run time (tests, embedding programs); InvalidArgument if the name is taken.
void register_runner(const std::string& kind, RunnerKind runner);

// SplitMix64 of a sweep seed. Runners derive their engine seeds from it, so that neighbouring
// sweep seeds (0, 1, 2) do not give overlapping env seeds (an env batch uses seed + i).
uint64_t mix_seed(uint64_t seed);

}  // namespace shoal::sweep
