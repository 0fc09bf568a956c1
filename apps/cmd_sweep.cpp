// `shoal sweep CONFIG.json [--out DIR] [--dry-run] [--only KEY=VALUE ...]`: a grid of runs
// (sweep/), resumable, and across MPI ranks under mpirun when shoal is built with SHOAL_WITH_MPI.
#include <cstdio>
#include <memory>

#include "apps/commands.h"
#include "core/error.h"
#include "sweep/sweep.h"

namespace shoal::cli {
namespace {

struct SweepArgs {
  std::string config;
  sweep::SweepOptions options;
  bool quiet = false;
};

void run_sweep_command(SweepArgs& a) {
  a.options.progress = !a.quiet;
  // Under mpirun the ranks share the sweep; a build without MPI refuses more than one rank
  // (each would run the whole sweep) and runs a 1-rank launch locally.
  const int world = sweep::launcher_world_size();
  const bool use_mpi = world > 1 || (sweep::mpi_built() && sweep::launched_by_mpi());
  const sweep::SweepReport r =
      use_mpi ? sweep::run_sweep_mpi(a.config, a.options)
              : sweep::run_sweep(sweep::load_sweep_config(a.config), a.options);
  if (!r.root || a.options.dry_run) return;
  std::printf(
      "sweep: %lld runs: %lld stored before, %lld executed (%lld failed), %.2f s, %d rank%s\n",
      static_cast<long long>(r.total), static_cast<long long>(r.skipped),
      static_cast<long long>(r.executed), static_cast<long long>(r.failed), r.wall_s, r.ranks,
      r.ranks == 1 ? "" : "s");
  for (const auto& f : r.files) std::printf("  %s\n", f.c_str());
  if (r.failed > 0)
    throw Error(std::to_string(r.failed) + " run(s) failed (see above); rerun to retry them");
}

}  // namespace

void add_sweep_command(CLI::App& app) {
  auto args = std::make_shared<SweepArgs>();
  auto* cmd = app.add_subcommand(
      "sweep", "Run a grid of runs x seeds (docs/sweeps.md); resumable; MPI-aware under mpirun");
  cmd->add_option("config", args->config, "Sweep config (JSON)")->required();
  cmd->add_option("--out", args->options.out, "Output folder (overrides the config's \"out\")");
  cmd->add_flag("--dry-run", args->options.dry_run, "List the runs and whether each is stored");
  cmd->add_option("--threads", args->options.threads,
                  "Engine threads per run (overrides \"num_threads\"; default: cores / ranks)");
  cmd->add_option("--only", args->options.only,
                  "Run only the runs with KEY=VALUE (repeatable; same key: either value): a run "
                  "parameter, a dotted path such as expert.arm, or seed=A-B")
      ->allow_extra_args(false);
  cmd->add_flag("--quiet", args->quiet, "No progress line");
  cmd->callback([args] { run_sweep_command(*args); });
}

}  // namespace shoal::cli
