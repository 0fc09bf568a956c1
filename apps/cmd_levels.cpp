// `shoal levels export|check`: generated Monster Kong levels as map files, and the solvability
// check of a level range with its distribution (docs/monster_kong.md, "Generated levels").
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <set>

#include "apps/commands.h"
#include "core/error.h"
#include "core/parallel_for.h"
#include "envs/monster_kong/env.h"
#include "envs/monster_kong/levels.h"

namespace shoal::cli {
namespace {

struct LevelArgs {
  std::string family = "target";
  int64_t start = 0, count = 100;
  std::string knobs;  // more "levels" keys as JSON
  std::string out;
  std::string csv;
  int threads = 2;
};

KongLevelRange range_of(const LevelArgs& a) {
  nlohmann::json levels = nlohmann::json::object();
  if (!a.knobs.empty()) levels = parse_json_option("--knobs", a.knobs);
  if (!levels.is_object())
    throw InvalidArgument("--knobs " + a.knobs + " must be a JSON object of level knobs");
  levels["family"] = a.family;
  levels["start"] = a.start;
  levels["count"] = a.count;
  const KongLevelRange r = parse_kong_levels(levels);
  if (r.count == 0) throw InvalidArgument("--count must be at least 1 here");
  return r;
}

void add_range_options(CLI::App* cmd, LevelArgs& a) {
  cmd->add_option("--family", a.family, "target, ladder or fire")->capture_default_str();
  cmd->add_option("--start", a.start, "First level id")->capture_default_str();
  cmd->add_option("--count", a.count, "Number of levels")->capture_default_str();
  cmd->add_option("--knobs", a.knobs, "More level keys as JSON, e.g. '{\"floors\": [3, 4]}'");
}

// Writes DIR/<family>_<id>.csv for each level of the range.
void export_levels(const LevelArgs& a) {
  const KongLevelRange r = range_of(a);
  std::filesystem::create_directories(a.out);
  const std::string knobs = kong_levels_json({r.knobs, 0, 0}).dump();
  for (int64_t id = r.start; id < r.start + r.count; ++id) {
    const auto level = kong_level(r.knobs, KongParams{}, id);
    char name[64];
    std::snprintf(name, sizeof name, "%s_%06lld.csv", r.knobs.family.c_str(),
                  static_cast<long long>(id));
    const auto path = std::filesystem::path(a.out) / name;
    std::ofstream file(path);
    file << format_kong_map(level->map, "Monster Kong generated level " + r.knobs.family + " " +
                                            std::to_string(id) + ", shortest win " +
                                            std::to_string(level->solution_steps) +
                                            " agent steps at action repeat 4\nknobs " + knobs);
    if (!file) throw FileError(path.string() + ": cannot write the level");
  }
  std::printf("wrote %lld levels to %s\n", static_cast<long long>(r.count), a.out.c_str());
}

// One line of a histogram table: value -> count.
void print_histogram(const char* what, const std::map<int32_t, int64_t>& h) {
  std::printf("  %-18s", what);
  for (const auto& [v, n] : h) std::printf(" %d:%lld", v, static_cast<long long>(n));
  std::printf("\n");
}

// Generates and proves every level of the range; prints levels/s, duplicates and histograms.
void check_levels(const LevelArgs& a) {
  const KongLevelRange r = range_of(a);
  std::vector<std::shared_ptr<const KongLevel>> levels(static_cast<std::size_t>(r.count));
  std::vector<std::string> errors(levels.size());
  const auto t0 = std::chrono::steady_clock::now();
  parallel_for(r.count, ParallelConfig{a.threads, 64, false}, [&](int64_t begin, int64_t end) {
    for (int64_t k = begin; k < end; ++k) {
      try {
        levels[k] = kong_level(r.knobs, KongParams{}, r.start + k);
      } catch (const std::exception& e) {
        errors[k] = e.what();
      }
    }
  });
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  int64_t failed = 0, unsolvable = 0;
  std::set<std::vector<uint8_t>> distinct;
  std::map<int32_t, int64_t> floors, ladders, gaps, pits, monsters, steps;
  std::ofstream csv;
  if (!a.csv.empty()) {
    csv.open(a.csv);
    if (!csv) throw FileError(a.csv + ": cannot write");
    csv << "id,floors,ladders,gaps,fire_cells,monsters,solution_steps,attempt\n";
  }
  for (std::size_t k = 0; k < levels.size(); ++k) {
    if (!errors[k].empty()) {
      ++failed;
      std::fprintf(stderr, "level %lld: %s\n", static_cast<long long>(r.start + k),
                   errors[k].c_str());
      continue;
    }
    const KongLevel& l = *levels[k];
    unsolvable += l.unsolvable;
    distinct.insert(l.map.codes);
    const KongMapFeatures f = kong_map_features(l.map);
    ++floors[f.floors];
    ++ladders[f.ladders];
    ++gaps[f.gaps];
    ++pits[f.pits];
    ++monsters[f.monsters];
    ++steps[(l.solution_steps / 5) * 5];
    if (csv)
      csv << r.start + static_cast<int64_t>(k) << ',' << f.floors << ',' << f.ladders << ','
          << f.gaps << ',' << f.pits << ',' << f.monsters << ',' << l.solution_steps << ','
          << l.attempt << '\n';
  }
  const auto n = static_cast<double>(r.count);
  std::printf(
      "%s levels %lld..%lld: %lld solvable within %d agent steps, %lld failed; %lld "
      "unsolvable attempts redrawn; duplicates %.4f (%zu distinct)\n",
      r.knobs.family.c_str(), static_cast<long long>(r.start),
      static_cast<long long>(r.start + r.count - 1), static_cast<long long>(r.count - failed),
      kKongLevelProofSteps, static_cast<long long>(failed), static_cast<long long>(unsolvable),
      1.0 - static_cast<double>(distinct.size()) / n, distinct.size());
  std::printf("generate + prove: %.1f levels/s on %d threads (%.2f s)\n", n / seconds, a.threads,
              seconds);
  print_histogram("floors", floors);
  print_histogram("ladders", ladders);
  print_histogram("gaps", gaps);
  print_histogram("fire cells", pits);
  print_histogram("monsters", monsters);
  print_histogram("solution (5-step bins)", steps);
  if (failed > 0) throw ConfigError(std::to_string(failed) + " levels failed (see above)");
}

}  // namespace

void add_levels_command(CLI::App& app) {
  auto* cmd = app.add_subcommand("levels", "Generated Monster Kong levels: export, check");
  cmd->require_subcommand(1);
  auto args = std::make_shared<LevelArgs>();

  auto* ex = cmd->add_subcommand("export", "Write each level of a range as a map CSV");
  add_range_options(ex, *args);
  ex->add_option("--out", args->out, "Output folder")->required();
  ex->callback([args] { export_levels(*args); });

  auto* check = cmd->add_subcommand(
      "check", "Generate and prove a range of levels; print levels/s, duplicates, histograms");
  add_range_options(check, *args);
  check->add_option("--csv", args->csv, "Per-level features and solution lengths as CSV");
  check->add_option("--threads", args->threads, "Threads")->capture_default_str();
  check->callback([args] { check_levels(*args); });
}

}  // namespace shoal::cli
