#pragma once
// A sweep config (JSON) and its expansion into runs: the Cartesian product of the grid's values
// less the excluded points, each configuration repeated for every seed, in a fixed order, each run
// with a stable id.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace shoal::sweep {

// One plot of the aggregate: metric `y` (mean, 95% CI bars) against grid parameter `x`, on a
// log x axis with "log_x": true (then every x value must be positive) and a log y axis with
// "log_y": true (for series orders of magnitude apart; every mean must be positive).
struct PlotSpec {
  std::string x, y;
  bool log_x = false;
  bool log_y = false;
};

struct SweepConfig {
  std::string name;
  std::string runner;  // a registered run kind (runner.h)
  // Grid keys (sorted, as JSON objects are) and their values, each list non-empty, no repeats.
  std::vector<std::pair<std::string, std::vector<nlohmann::json>>> grid;
  // Partial grid points whose runs are left out (each {grid key: value}; see docs/sweeps.md).
  std::vector<nlohmann::json> exclude;
  nlohmann::json fixed = nlohmann::json::object();  // parameters shared by every run
  std::vector<uint64_t> seeds;
  std::string out;              // output folder ("" -> "sweep_out/<name>")
  int threads = 0;              // engine threads per run; 0: the cores available to this process
  std::vector<PlotSpec> plots;  // empty: the defaults of aggregate.h
  bool plots_given = false;     // "plots" was in the file (an empty list means no plots)
  nlohmann::json source;        // the config as read, kept beside the results
};

// One run: a point of the grid and a seed.
struct SweepRun {
  int64_t index = 0;      // position in the expansion order
  nlohmann::json params;  // fixed ∪ grid point, as the user wrote them (runner defaults apart)
  uint64_t seed = 0;
  std::string id;         // hash of (runner, params, seed): names the run's record
  std::string config_id;  // hash of (runner, params): shared by the seeds of a configuration
};

// Parses a sweep config; `where` (a file name) prefixes the messages. ConfigError naming the key
// for an unknown key, a wrongly typed value, an empty or repeated grid list, a grid key that is
// also fixed, bad seeds, an unknown runner or run parameters the runner does not accept.
SweepConfig parse_sweep_config(const nlohmann::json& j, const std::string& where);

// Reads and parses a config file; FileError when it cannot be read or is not JSON.
SweepConfig load_sweep_config(const std::string& path);
nlohmann::json read_json_file(const std::string& path);

// Every run in expansion order: grid keys in sorted order with the last one varying fastest,
// seeds innermost (so the seeds of a configuration are adjacent).
std::vector<SweepRun> expand(const SweepConfig& config);

// The id of the run of `runner` with `params` (fixed ∪ grid point) and `seed`, as expand()
// gives it: another sweep can name a stored run by its parameters.
std::string run_id(const std::string& runner, const nlohmann::json& params, uint64_t seed);

// 64-bit FNV-1a of text as 16 hex digits: stable across builds and machines (std::hash is not).
std::string stable_hash(const std::string& text);

// Output folder of a config: config.out, or sweep_out/<name>.
std::string output_dir(const SweepConfig& config);

}  // namespace shoal::sweep
