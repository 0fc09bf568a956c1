#pragma once
// Running a sweep: expand the config, skip the runs already stored, execute the rest, store
// each record as it finishes, then rebuild results.jsonl, aggregate.csv and the plots.

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sweep/grid.h"
#include "sweep/runner.h"

namespace shoal::sweep {

struct SweepOptions {
  std::string out;       // overrides the config's "out"
  bool dry_run = false;  // list the runs and whether each is stored; execute nothing
  int threads = 0;       // overrides the config's "num_threads"; 0: keep it
  bool progress = true;  // progress line on stderr
  // KEY=VALUE filters (sweep/select.h): run only the matching runs; the aggregate and the
  // reports still cover every stored run of the config.
  std::vector<std::string> only;
};

struct SweepReport {
  int64_t total = 0, skipped = 0, executed = 0, failed = 0;
  int ranks = 1;
  double wall_s = 0;
  std::string out_dir;
  std::vector<std::string> files;  // results, aggregate, plots
  bool root = true;                // false on MPI ranks other than 0 (they write and print nothing)
};

// Runs one run and returns its record: id, config_id, runner, params, seed, metrics, and
// timing (the runner's timing plus wall_s, threads, rank), or {id, error} when the runner threw.
nlohmann::json execute_run(const SweepConfig& config, const SweepRun& run, const RunContext& ctx,
                           int rank);

// The whole sweep in this process. Failed runs are reported and not stored (a rerun retries
// them); SweepReport::failed counts them.
SweepReport run_sweep(const SweepConfig& config, const SweepOptions& options);

// Writes results.jsonl, aggregate.csv and plots/ from the stored records; returns the files.
class ResultStore;
std::vector<std::string> finish_sweep(const SweepConfig& config, const std::vector<SweepRun>& runs,
                                      const ResultStore& store);

// Engine threads per run: options, then the config, then the cores shared by `ranks_here`
// processes on this machine (at least 1).
int threads_per_run(const SweepConfig& config, const SweepOptions& options, int ranks_here);

// Prints the runs of a dry run (index, id, stored or not, seed, params) to stdout.
void print_dry_run(const SweepConfig& config, const SweepOptions& options);

// Whether shoal was built with SHOAL_WITH_MPI, and whether this process was started by an MPI
// launcher (mpirun sets OMPI_COMM_WORLD_SIZE / PMI_SIZE) with more than one rank.
bool mpi_built();
bool launched_by_mpi();
int launcher_world_size();

// The sweep across the ranks of MPI_COMM_WORLD (sweep_mpi.cpp): rank 0 reads the config and
// broadcasts it, hands out runs one at a time to whichever rank asks (itself included),
// stores the records as they arrive and writes the aggregate. Calls MPI_Init/MPI_Finalize.
// InvalidArgument when shoal was built without MPI.
SweepReport run_sweep_mpi(const std::string& config_path, const SweepOptions& options);

}  // namespace shoal::sweep
