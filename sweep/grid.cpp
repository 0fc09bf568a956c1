#include "sweep/grid.h"

#include <algorithm>
#include <cstdio>
#include <set>

#include "batch_envs/config.h"
#include "core/error.h"
#include "io/text_file.h"
#include "sweep/runner.h"

namespace shoal::sweep {
namespace {

using nlohmann::json;

const char* const kTopKeys[] = {"name",  "description", "runner",      "grid",  "exclude",
                                "fixed", "seeds",       "num_threads", "plots", "out"};

std::string valid_top_keys() {
  std::string s;
  for (const char* k : kTopKeys) s += (s.empty() ? "" : ", ") + std::string(k);
  return s;
}

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  throw ConfigError("sweep config " + where + ": " + what);
}

uint64_t seed_value(const json& v, const std::string& where, const std::string& key) {
  if (!v.is_number_integer() || (!v.is_number_unsigned() && v.get<int64_t>() < 0))
    fail(where, "'" + key + "' = " + v.dump() + " must be a non-negative integer");
  return v.get<uint64_t>();
}

std::vector<uint64_t> parse_seeds(const json& s, const std::string& where) {
  std::vector<uint64_t> seeds;
  if (s.is_array()) {
    for (std::size_t i = 0; i < s.size(); ++i)
      seeds.push_back(seed_value(s[i], where, "seeds[" + std::to_string(i) + "]"));
  } else if (s.is_object()) {
    for (const auto& [k, v] : s.items())
      if (k != "count" && k != "start")
        fail(where, "unknown key 'seeds." + k + "'; valid keys: count, start");
    if (!s.contains("count")) fail(where, "'seeds' needs a 'count'");
    const uint64_t count = seed_value(s["count"], where, "seeds.count");
    const uint64_t start = s.contains("start") ? seed_value(s["start"], where, "seeds.start") : 0;
    if (count > 1000000)
      fail(where, "'seeds.count' = " + std::to_string(count) + " is over 1000000");
    for (uint64_t k = 0; k < count; ++k) seeds.push_back(start + k);
  } else {
    fail(where,
         "'seeds' = " + s.dump() + " must be a list of seeds or {\"count\": n, \"start\": s}");
  }
  if (seeds.empty()) fail(where, "'seeds' is empty: a sweep needs at least one seed");
  std::set<uint64_t> seen;
  for (uint64_t x : seeds)
    if (!seen.insert(x).second) fail(where, "seed " + std::to_string(x) + " is listed twice");
  return seeds;
}

std::vector<PlotSpec> parse_plots(const json& p, const SweepConfig& c, const std::string& where) {
  const std::string form =
      "{\"x\": grid key, \"y\": metric} (and optionally \"log_x\": true, \"log_y\": true)";
  if (!p.is_array()) fail(where, "'plots' must be a list of " + form);
  std::vector<PlotSpec> plots;
  for (std::size_t i = 0; i < p.size(); ++i) {
    const std::string at = "plots[" + std::to_string(i) + "]";
    const json& e = p[i];
    const bool has_log_x = e.is_object() && e.contains("log_x");
    const bool has_log_y = e.is_object() && e.contains("log_y");
    if (!e.is_object() || !e.contains("x") || !e.contains("y") || !e["x"].is_string() ||
        !e["y"].is_string() || (has_log_x && !e["log_x"].is_boolean()) ||
        (has_log_y && !e["log_y"].is_boolean()) ||
        e.size() != 2u + (has_log_x ? 1u : 0u) + (has_log_y ? 1u : 0u))
      fail(where, "'" + at + "' = " + e.dump() + " must be " + form);
    PlotSpec s{e["x"].get<std::string>(), e["y"].get<std::string>(),
               has_log_x && e["log_x"].get<bool>(), has_log_y && e["log_y"].get<bool>()};
    bool numeric = false, found = false;
    for (const auto& [key, values] : c.grid)
      if (key == s.x) {
        found = true;
        numeric = true;
        for (const auto& v : values) numeric = numeric && v.is_number();
      }
    if (!found) fail(where, "'" + at + ".x' = \"" + s.x + "\" is not a grid key");
    if (!numeric) fail(where, "'" + at + ".x' = \"" + s.x + "\": its grid values must be numbers");
    if (s.log_x)
      for (const auto& [key, values] : c.grid)
        for (const auto& v : values)
          if (key == s.x && !(v.get<double>() > 0))
            fail(where,
                 "'" + at + "': log_x needs positive values of '" + s.x + "', got " + v.dump());
    plots.push_back(s);
  }
  return plots;
}

// `exclude`: points of the grid to leave out, each a partial point {grid key: value} that drops
// every run matching all its keys (a grid that is not a full product, such as a game whose
// table stops at a smaller h_max). Every key must be a grid key and every value one of its
// values, so a typo cannot silently exclude nothing.
std::vector<json> parse_exclude(const json& e, const SweepConfig& c, const std::string& where) {
  if (!e.is_array()) fail(where, "'exclude' must be a list of {grid key: value} objects");
  std::vector<json> points;
  for (std::size_t i = 0; i < e.size(); ++i) {
    const std::string at = "exclude[" + std::to_string(i) + "]";
    if (!e[i].is_object() || e[i].empty())
      fail(where, "'" + at + "' = " + e[i].dump() + " must be a non-empty {grid key: value}");
    for (const auto& item : e[i].items()) {
      // Named copies: clang before 16 cannot capture a structured binding in a lambda.
      const std::string& k = item.key();
      const json& v = item.value();
      const auto key =
          std::find_if(c.grid.begin(), c.grid.end(), [&](const auto& g) { return g.first == k; });
      if (key == c.grid.end()) fail(where, "'" + at + "." + k + "' is not a grid key");
      if (std::find(key->second.begin(), key->second.end(), v) == key->second.end())
        fail(where, "'" + at + "." + k + "' = " + v.dump() + " is not one of the grid's values");
    }
    points.push_back(e[i]);
  }
  return points;
}

bool excluded(const json& params, const std::vector<json>& exclude) {
  for (const json& point : exclude) {
    bool all = true;
    for (const auto& [k, v] : point.items()) all = all && params[k] == v;
    if (all) return true;
  }
  return false;
}

}  // namespace

std::string stable_hash(const std::string& text) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char ch : text) {
    h ^= ch;
    h *= 0x100000001b3ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

SweepConfig parse_sweep_config(const json& j, const std::string& where) {
  if (!j.is_object()) fail(where, std::string("must be a JSON object, got ") + j.type_name());
  for (const auto& [k, v] : j.items()) {
    bool known = false;
    for (const char* name : kTopKeys) known = known || k == name;
    if (!known) fail(where, "unknown key '" + k + "'; valid keys: " + valid_top_keys());
  }
  auto string_key = [&](const char* key, bool required) {
    if (!j.contains(key)) {
      if (required) fail(where, std::string("missing key '") + key + "'");
      return std::string();
    }
    if (!j[key].is_string())
      fail(where, std::string("'") + key + "' = " + j[key].dump() + " must be a string");
    return j[key].get<std::string>();
  };
  SweepConfig c;
  c.source = j;
  c.name = string_key("name", true);
  if (c.name.empty() || c.name.find('/') != std::string::npos)
    fail(where, "'name' = \"" + c.name + "\" must be a non-empty name without '/'");
  string_key("description", false);
  c.runner = string_key("runner", true);
  c.out = string_key("out", false);
  const RunnerKind& runner = find_runner(c.runner);  // ConfigError listing the kinds

  if (j.contains("grid")) {
    const json& g = j["grid"];
    if (!g.is_object()) fail(where, "'grid' must be an object of key: [values]");
    for (const auto& [k, v] : g.items()) {
      if (!v.is_array())
        fail(where, "'grid." + k + "' = " + v.dump() + " must be a list of values");
      if (v.empty()) fail(where, "'grid." + k + "' is empty: give at least one value");
      std::set<std::string> seen;
      for (const auto& x : v)
        if (!seen.insert(x.dump()).second)
          fail(where, "'grid." + k + "' lists " + x.dump() + " twice");
      c.grid.emplace_back(k, std::vector<json>(v.begin(), v.end()));
    }
  }
  if (j.contains("exclude")) c.exclude = parse_exclude(j["exclude"], c, where);
  if (j.contains("fixed")) {
    if (!j["fixed"].is_object()) fail(where, "'fixed' must be an object of key: value");
    c.fixed = j["fixed"];
    for (const auto& [k, v] : c.grid)
      if (c.fixed.contains(k)) fail(where, "'" + k + "' is both in 'grid' and in 'fixed'");
  }
  if (!j.contains("seeds")) fail(where, "missing key 'seeds'");
  c.seeds = parse_seeds(j["seeds"], where);
  if (j.contains("num_threads")) {
    const json& t = j["num_threads"];
    if (!t.is_number_integer() || t.get<int64_t>() < 0 || t.get<int64_t>() > 1024)
      fail(where, "'num_threads' = " + t.dump() + " must be an integer in [0, 1024] (0: auto)");
    c.threads = t.get<int>();
  }
  if (j.contains("plots")) {
    c.plots = parse_plots(j["plots"], c, where);
    c.plots_given = true;
  }

  // Every configuration's parameters must be ones the runner accepts, before anything runs:
  // the fixed ones first, then each grid value on top of them.
  // A kind with a validate function also checks the values.
  const auto check = [&](const json& p) {
    const json merged = merge_config(c.runner, runner.defaults, p);
    if (runner.validate) runner.validate(merged);
  };
  try {
    check(c.fixed);
  } catch (const ConfigError& e) {
    fail(where, std::string("run parameters in 'fixed': ") + e.what());
  }
  for (const auto& [k, values] : c.grid)
    for (const auto& v : values) {
      json p = c.fixed;
      p[k] = v;
      try {
        check(p);
      } catch (const ConfigError& e) {
        fail(where, "run parameter 'grid." + k + "': " + e.what());
      }
    }
  if (!c.exclude.empty() && expand(c).empty()) fail(where, "'exclude' leaves no run");
  return c;
}

json read_json_file(const std::string& path) {
  // read_text_file names a folder as such; a stream opens one and reads it as empty, which was
  // reported as a JSON syntax error (`shoal sweep DIRECTORY`).
  const std::string text = read_text_file(path);
  try {
    return json::parse(text);
  } catch (const json::parse_error& e) {
    throw FileError(path + ": not valid JSON: " + e.what());
  }
}

SweepConfig load_sweep_config(const std::string& path) {
  return parse_sweep_config(read_json_file(path), path);
}

std::vector<SweepRun> expand(const SweepConfig& config) {
  std::vector<SweepRun> runs;
  std::vector<std::size_t> digit(config.grid.size(), 0);
  for (;;) {
    json params = config.fixed;
    for (std::size_t k = 0; k < config.grid.size(); ++k)
      params[config.grid[k].first] = config.grid[k].second[digit[k]];
    // json objects keep their keys sorted, so dump() is a canonical form of the parameters.
    const std::string canonical = config.runner + "\n" + params.dump();
    const std::string config_id = stable_hash(canonical);
    const bool skip = excluded(params, config.exclude);
    for (uint64_t seed : skip ? std::vector<uint64_t>{} : config.seeds) {
      SweepRun r;
      r.index = static_cast<int64_t>(runs.size());
      r.params = params;
      r.seed = seed;
      r.id = run_id(config.runner, params, seed);
      r.config_id = config_id;
      runs.push_back(std::move(r));
    }
    // Odometer step, last key fastest.
    std::size_t k = config.grid.size();
    while (k > 0) {
      --k;
      if (++digit[k] < config.grid[k].second.size()) break;
      digit[k] = 0;
      if (k == 0) return runs;
    }
    if (config.grid.empty()) return runs;
  }
}

std::string run_id(const std::string& runner, const nlohmann::json& params, uint64_t seed) {
  // json objects keep their keys sorted, so dump() is a canonical form of the parameters.
  return stable_hash(runner + "\n" + params.dump() + "\nseed " + std::to_string(seed));
}

std::string output_dir(const SweepConfig& config) {
  return config.out.empty() ? "sweep_out/" + config.name : config.out;
}

}  // namespace shoal::sweep
