#include "sweep/sweep.h"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <map>

#include "batch_envs/config.h"
#include "core/error.h"
#include "core/parallel_for.h"
#include "io/text_file.h"
#include "sweep/aggregate.h"
#include "sweep/build_id.h"
#include "sweep/build_ledger.h"
#include "sweep/progress.h"
#include "sweep/select.h"
#include "sweep/store.h"

namespace shoal::sweep {

nlohmann::json execute_run(const SweepConfig& config, const SweepRun& run, const RunContext& ctx,
                           int rank) {
  const RunnerKind& runner = find_runner(config.runner);
  const auto t0 = std::chrono::steady_clock::now();
  RunOutput out;
  RunContext run_ctx = ctx;
  run_ctx.run_id = run.id;
  // Inside a sweep the run's folder keeps the builds that started it until it finishes, so that
  // a record of a run resumed by another build says so (sweep/build_ledger.h).
  const bool in_sweep = !ctx.out_dir.empty();
  const std::filesystem::path run_dir = std::filesystem::path(ctx.out_dir) / "artifacts" / run.id;
  std::error_code ec;
  const bool made_dir = in_sweep && !std::filesystem::exists(run_dir, ec);
  std::vector<std::string> builds = {build_commit()};
  try {
    if (in_sweep) builds = enter_build_ledger(run_dir, build_commit());
    out = runner.run(merge_config(config.runner, runner.defaults, run.params), run.seed, run_ctx);
  } catch (const std::exception& e) {
    return {{"id", run.id}, {"error", e.what()}};
  }
  if (in_sweep) close_build_ledger(run_dir, made_dir);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json timing = out.timing;
  timing["wall_s"] = wall;
  timing["threads"] = ctx.threads;
  timing["rank"] = rank;
  // Every record names the source it was built from, whatever its kind.
  timing["commit"] = build_commit();
  if (builds.size() > 1) timing["builds"] = builds;
  nlohmann::json record = {
      {"id", run.id},         {"config_id", run.config_id}, {"runner", config.runner},
      {"params", run.params}, {"seed", run.seed},           {"metrics", out.metrics},
      {"timing", timing}};
  // A build that cannot be rebuilt elsewhere (a dirty tree), or a run that several builds
  // trained, marks no record deterministic.
  mark_determinism(record, runner.deterministic, out.deterministic, build_commit(), builds);
  return record;
}

int threads_per_run(const SweepConfig& config, const SweepOptions& options, int ranks_here) {
  if (options.threads > 0) return options.threads;
  if (config.threads > 0) return config.threads;
  return std::max(1, max_threads() / std::max(1, ranks_here));
}

std::vector<std::string> finish_sweep(const SweepConfig& config, const std::vector<SweepRun>& runs,
                                      const ResultStore& store) {
  const auto records = store.load();
  std::vector<std::string> files;
  files.push_back(store.write_results(runs, records));
  const auto aggregates = aggregate(runs, records);
  const std::string csv = (std::filesystem::path(store.dir()) / "aggregate.csv").string();
  write_aggregate_csv(csv, config, aggregates);
  files.push_back(csv);
  const std::string cfg = (std::filesystem::path(store.dir()) / "sweep.json").string();
  write_file_atomically(cfg, config.source.dump(2) + "\n");
  files.push_back(cfg);
  for (auto& f :
       write_plots((std::filesystem::path(store.dir()) / "plots").string(), config, aggregates))
    files.push_back(f);
  // The kind's own summary, from the records of this config in run order.
  const RunnerKind& runner = find_runner(config.runner);
  if (runner.report) {
    std::vector<nlohmann::json> ordered;
    for (const auto& r : runs)
      if (const auto it = records.find(r.id); it != records.end()) ordered.push_back(it->second);
    if (!ordered.empty())
      for (auto& f : runner.report(store.dir(), ordered)) files.push_back(f);
  }
  return files;
}

void print_dry_run(const SweepConfig& config, const SweepOptions& options) {
  const std::string out = options.out.empty() ? output_dir(config) : options.out;
  const auto all = expand(config);
  const auto runs = select_runs(all, options.only);
  // Only read what is stored: a dry run creates nothing.
  std::map<std::string, bool> stored;
  const auto runs_dir = std::filesystem::path(out) / "runs";
  if (std::filesystem::is_directory(runs_dir))
    for (const auto& e : std::filesystem::directory_iterator(runs_dir))
      if (e.path().extension() == ".json") stored[e.path().stem().string()] = true;
  std::printf("%6s %-16s %-7s %6s  %s\n", "index", "id", "stored", "seed", "params");
  for (const auto& r : runs)
    std::printf("%6lld %-16s %-7s %6llu  %s\n", static_cast<long long>(r.index), r.id.c_str(),
                stored.count(r.id) ? "yes" : "no", static_cast<unsigned long long>(r.seed),
                r.params.dump().c_str());
  std::printf("sweep %s: %zu runs (%zu configurations x %zu seeds)", config.name.c_str(),
              all.size(), all.size() / config.seeds.size(), config.seeds.size());
  if (runs.size() != all.size()) std::printf(", %zu selected by --only", runs.size());
  std::printf(", runner %s, out %s\n", config.runner.c_str(), out.c_str());
}

SweepReport run_sweep(const SweepConfig& config, const SweepOptions& options) {
  SweepReport report;
  report.out_dir = options.out.empty() ? output_dir(config) : options.out;
  const auto runs = expand(config);
  const auto selected = select_runs(runs, options.only);
  report.total = static_cast<int64_t>(selected.size());
  if (options.dry_run) {
    print_dry_run(config, options);
    return report;
  }
  ResultStore store(report.out_dir);
  const auto records = store.load();
  std::vector<const SweepRun*> pending;
  for (const auto& r : selected)
    if (!records.count(r.id)) pending.push_back(&r);
  report.skipped = report.total - static_cast<int64_t>(pending.size());

  const RunContext ctx{threads_per_run(config, options, 1), report.out_dir, ""};
  Progress progress(report.total, report.skipped, options.progress);
  for (const SweepRun* run : pending) {
    const auto record = execute_run(config, *run, ctx, 0);
    const bool ok = !record.contains("error");
    if (ok)
      store.put(record);
    else
      std::fprintf(stderr, "[sweep] run %lld (%s, seed %llu, %s) failed: %s\n",
                   static_cast<long long>(run->index), run->id.c_str(),
                   static_cast<unsigned long long>(run->seed), run->params.dump().c_str(),
                   record["error"].get<std::string>().c_str());
    progress.finished(ok);
  }
  progress.close();
  report.executed = progress.executed();
  report.failed = progress.failed();
  report.files = finish_sweep(config, runs, store);
  report.wall_s = progress.elapsed_s();
  return report;
}

namespace {
const char* const kLauncherVars[] = {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"};
}  // namespace

bool launched_by_mpi() {
  for (const char* var : kLauncherVars)
    if (std::getenv(var)) return true;
  return false;
}

int launcher_world_size() {
  for (const char* var : kLauncherVars)
    if (const char* v = std::getenv(var)) return std::max(1, std::atoi(v));
  return 1;
}

}  // namespace shoal::sweep
