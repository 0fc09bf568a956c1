// The MPI sweep (built with SHOAL_WITH_MPI). Rank 0 is the only one that touches the output
// folder: it reads the config, works out the pending runs and then serves a work queue. Every
// rank (rank 0 too, on a second thread) asks for one run at a time, so ranks that draw cheap
// runs simply take more of them; each answer carries the record of the asker's previous run,
// which rank 0 stores at once, so a killed MPI sweep resumes like a local one.
#include <mpi.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <deque>
#include <mutex>
#include <thread>

#include "kernels/error.h"
#include "sweep/progress.h"
#include "sweep/store.h"
#include "sweep/sweep.h"

namespace shoal::sweep {
namespace {

constexpr int kTagResult = 1;  // worker -> 0: record of the last run ("" on the first ask)
constexpr int kTagWork = 2;    // 0 -> worker: run index, or -1 when the queue is empty

int local_ranks(int world) {
  if (const char* v = std::getenv("OMPI_COMM_WORLD_LOCAL_SIZE")) return std::max(1, std::atoi(v));
  return world;
}

void broadcast_text(std::string& text, int rank) {
  long long n = static_cast<long long>(text.size());
  MPI_Bcast(&n, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  if (rank != 0) text.resize(static_cast<std::size_t>(n));
  if (n > 0) MPI_Bcast(text.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
}

void worker_loop(const SweepConfig& config, const std::vector<SweepRun>& runs,
                 const RunContext& ctx, int rank) {
  std::string message;
  for (;;) {
    MPI_Send(message.data(), static_cast<int>(message.size()), MPI_CHAR, 0, kTagResult,
             MPI_COMM_WORLD);
    long long index = -1;
    MPI_Recv(&index, 1, MPI_LONG_LONG, 0, kTagWork, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
    if (index < 0) return;
    message = execute_run(config, runs.at(static_cast<std::size_t>(index)), ctx, rank).dump();
  }
}

// Rank 0 runs three threads: the main one serves the queue to the other ranks (the only MPI
// caller, so MPI_THREAD_FUNNELED suffices), one executes runs from the same queue, and one
// writes records to the store. Writing apart keeps a record's fsync from delaying the answer
// to the next rank that asks for work.
void serve(const SweepConfig& config, const std::vector<SweepRun>& runs,
           std::deque<long long> queue, const RunContext& ctx, int world, const ResultStore& store,
           Progress& progress) {
  std::mutex mutex;
  std::condition_variable wake_writer;
  std::deque<nlohmann::json> to_write;
  bool closing = false;
  std::string write_error;
  std::atomic<bool> local_finished{false}, write_failed{false};
  auto take = [&]() -> long long {
    std::lock_guard lock(mutex);
    if (queue.empty()) return -1;
    const long long i = queue.front();
    queue.pop_front();
    return i;
  };
  auto hand_to_writer = [&](nlohmann::json record) {
    std::lock_guard lock(mutex);
    to_write.push_back(std::move(record));
    wake_writer.notify_one();
  };
  std::thread writer([&] {
    for (;;) {
      std::unique_lock lock(mutex);
      wake_writer.wait(lock, [&] { return closing || !to_write.empty(); });
      if (to_write.empty()) return;
      const nlohmann::json record = std::move(to_write.front());
      to_write.pop_front();
      lock.unlock();
      const bool ok = !record.contains("error");
      try {
        if (ok) store.put(record);
      } catch (const std::exception& e) {
        lock.lock();
        write_error = e.what();
        write_failed = true;
        return;
      }
      if (!ok)
        std::fprintf(stderr, "[sweep] run %s failed: %s\n", record["id"].get<std::string>().c_str(),
                     record["error"].get<std::string>().c_str());
      progress.finished(ok);
    }
  });
  std::thread local([&] {
    for (long long i; (i = take()) >= 0;)
      hand_to_writer(execute_run(config, runs[static_cast<std::size_t>(i)], ctx, 0));
    local_finished = true;
  });

  int active = world - 1;
  while (active > 0 || !local_finished) {
    if (write_failed) {
      // The other ranks wait on this one: stop them all rather than lose records silently.
      std::fprintf(stderr, "shoal: %s\n", write_error.c_str());
      MPI_Abort(MPI_COMM_WORLD, 2);
    }
    int flag = 0;
    MPI_Status status;
    MPI_Iprobe(MPI_ANY_SOURCE, kTagResult, MPI_COMM_WORLD, &flag, &status);
    if (!flag) {
      // Polling with a short sleep: a blocking receive would spin a core in OpenMPI.
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      continue;
    }
    int length = 0;
    MPI_Get_count(&status, MPI_CHAR, &length);
    std::string text(static_cast<std::size_t>(length), '\0');
    MPI_Recv(text.data(), length, MPI_CHAR, status.MPI_SOURCE, kTagResult, MPI_COMM_WORLD,
             MPI_STATUS_IGNORE);
    // Answer first, then hand the record on.
    const long long next = take();
    MPI_Send(&next, 1, MPI_LONG_LONG, status.MPI_SOURCE, kTagWork, MPI_COMM_WORLD);
    if (next < 0) --active;
    if (!text.empty()) hand_to_writer(nlohmann::json::parse(text));
  }
  local.join();
  {
    std::lock_guard lock(mutex);
    closing = true;
    wake_writer.notify_one();
  }
  writer.join();
  if (write_failed) throw FileError(write_error);
}

}  // namespace

bool mpi_built() { return true; }

SweepReport run_sweep_mpi(const std::string& config_path, const SweepOptions& options) {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  int rank = 0, world = 1;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank);
  MPI_Comm_size(MPI_COMM_WORLD, &world);
  SweepReport report;
  report.ranks = world;
  report.root = rank == 0;

  // Rank 0 alone reads the file and the store; an empty broadcast tells the others to stop.
  std::string text;
  std::exception_ptr error;
  std::unique_ptr<ResultStore> store;
  SweepConfig config;
  std::vector<SweepRun> runs;
  std::deque<long long> queue;
  if (rank == 0) {
    try {
      config = load_sweep_config(config_path);
      runs = expand(config);
      report.total = static_cast<int64_t>(runs.size());
      report.out_dir = options.out.empty() ? output_dir(config) : options.out;
      if (options.dry_run) {
        print_dry_run(config, options);
      } else {
        store = std::make_unique<ResultStore>(report.out_dir);
        const auto records = store->load();
        for (const auto& r : runs)
          if (!records.count(r.id)) queue.push_back(r.index);
        report.skipped = report.total - static_cast<int64_t>(queue.size());
        text = config.source.dump();
      }
    } catch (...) {
      error = std::current_exception();
    }
  }
  broadcast_text(text, rank);
  if (text.empty()) {
    MPI_Finalize();
    if (error) std::rethrow_exception(error);
    return report;
  }

  // Every rank keeps its runs' own files (checkpoints, artifacts) under the same folder name:
  // a kind whose runs read another run's artifacts needs a shared file system across machines.
  const RunContext ctx{threads_per_run(config, options, local_ranks(world)),
                       options.out.empty() ? output_dir(config) : options.out, ""};
  if (rank != 0) {
    config = parse_sweep_config(nlohmann::json::parse(text), config_path);
    runs = expand(config);
    worker_loop(config, runs, ctx, rank);
    MPI_Finalize();
    return report;
  }
  // From here on the other ranks wait on rank 0: any failure must abort them all.
  try {
    Progress progress(report.total, report.skipped, options.progress);
    serve(config, runs, std::move(queue), ctx, world, *store, progress);
    progress.close();
    report.executed = progress.executed();
    report.failed = progress.failed();
    report.files = finish_sweep(config, runs, *store);
    report.wall_s = progress.elapsed_s();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "shoal: %s\n", e.what());
    MPI_Abort(MPI_COMM_WORLD, 2);
  }
  MPI_Finalize();
  return report;
}

}  // namespace shoal::sweep
