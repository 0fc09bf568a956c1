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

#include "core/error.h"
#include "sweep/progress.h"
#include "sweep/select.h"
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

// The runs not yet handed out; rank 0's serving loop and its local executor both take from it.
class WorkQueue {
 public:
  explicit WorkQueue(std::deque<long long> queue) : queue_(std::move(queue)) {}
  // The next run index, or -1 when none is left.
  long long take() {
    std::lock_guard lock(mutex_);
    if (queue_.empty()) return -1;
    const long long i = queue_.front();
    queue_.pop_front();
    return i;
  }

 private:
  std::mutex mutex_;
  std::deque<long long> queue_;
};

// Writes records to the store on a thread of its own: a record's fsync must not delay the
// answer to the next rank that asks for work. A failed write stops the writer; failed() tells
// the serving loop, which must then abort every rank rather than lose records silently.
class RecordWriter {
 public:
  RecordWriter(const ResultStore& store, Progress& progress)
      : store_(store), progress_(progress), thread_([this] { loop(); }) {}
  ~RecordWriter() { finish(); }

  void put(nlohmann::json record) {
    std::lock_guard lock(mutex_);
    pending_.push_back(std::move(record));
    wake_.notify_one();
  }
  bool failed() const { return failed_; }
  std::string error() {
    std::lock_guard lock(mutex_);
    return error_;
  }
  // Writes what is pending and joins the thread; FileError if a write failed.
  void close() {
    finish();
    if (failed_) throw FileError(error());
  }

 private:
  void finish() {
    {
      std::lock_guard lock(mutex_);
      closing_ = true;
      wake_.notify_one();
    }
    if (thread_.joinable()) thread_.join();
  }
  void loop() {
    for (;;) {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return closing_ || !pending_.empty(); });
      if (pending_.empty()) return;
      const nlohmann::json record = std::move(pending_.front());
      pending_.pop_front();
      lock.unlock();
      const bool ok = !record.contains("error");
      try {
        if (ok) store_.put(record);
      } catch (const std::exception& e) {
        lock.lock();
        error_ = e.what();
        failed_ = true;
        return;
      }
      if (!ok)
        std::fprintf(stderr, "[sweep] run %s failed: %s\n", record["id"].get<std::string>().c_str(),
                     record["error"].get<std::string>().c_str());
      progress_.finished(ok);
    }
  }

  const ResultStore& store_;
  Progress& progress_;
  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<nlohmann::json> pending_;
  bool closing_ = false;
  std::string error_;
  std::atomic<bool> failed_{false};
  std::thread thread_;  // last: it starts once every other member exists
};

// Rank 0's main thread: answers every other rank's request with the next run index (-1 when
// none is left) and passes the record that came with the request to the writer, until every
// rank has been told to stop and the local executor is done.
void answer_ranks(WorkQueue& work, RecordWriter& writer, int others,
                  const std::atomic<bool>& local_finished) {
  int active = others;
  while (active > 0 || !local_finished) {
    if (writer.failed()) {
      std::fprintf(stderr, "shoal: %s\n", writer.error().c_str());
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
    const long long next = work.take();
    MPI_Send(&next, 1, MPI_LONG_LONG, status.MPI_SOURCE, kTagWork, MPI_COMM_WORLD);
    if (next < 0) --active;
    if (!text.empty()) writer.put(nlohmann::json::parse(text));
  }
}

// Rank 0 runs three threads: the main one serves the queue to the other ranks (the only MPI
// caller, so MPI_THREAD_FUNNELED suffices), one executes runs from the same queue, and the
// record writer.
void serve(const SweepConfig& config, const std::vector<SweepRun>& runs,
           std::deque<long long> queue, const RunContext& ctx, int world, const ResultStore& store,
           Progress& progress) {
  WorkQueue work(std::move(queue));
  RecordWriter writer(store, progress);
  std::atomic<bool> local_finished{false};
  std::thread local([&] {
    for (long long i; (i = work.take()) >= 0;)
      writer.put(execute_run(config, runs[static_cast<std::size_t>(i)], ctx, 0));
    local_finished = true;
  });
  answer_ranks(work, writer, world - 1, local_finished);
  local.join();
  writer.close();
}

// Rank 0's start: reads the config and the store and queues the runs not yet stored. Returns
// the config text to broadcast, or "" when the others should stop (a dry run, or an error,
// which goes to `error` and is rethrown after MPI_Finalize).
std::string prepare_root(const std::string& config_path, const SweepOptions& options,
                         SweepReport& report, SweepConfig& config, std::vector<SweepRun>& runs,
                         std::unique_ptr<ResultStore>& store, std::deque<long long>& queue,
                         std::exception_ptr& error) {
  try {
    config = load_sweep_config(config_path);
    runs = expand(config);
    const auto selected = select_runs(runs, options.only);
    report.total = static_cast<int64_t>(selected.size());
    report.out_dir = options.out.empty() ? output_dir(config) : options.out;
    if (options.dry_run) {
      print_dry_run(config, options);
      return "";
    }
    store = std::make_unique<ResultStore>(report.out_dir);
    const auto records = store->load();
    for (const auto& r : selected)
      if (!records.count(r.id)) queue.push_back(r.index);
    report.skipped = report.total - static_cast<int64_t>(queue.size());
    return config.source.dump();
  } catch (...) {
    error = std::current_exception();
    return "";
  }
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
  if (rank == 0)
    text = prepare_root(config_path, options, report, config, runs, store, queue, error);
  broadcast_text(text, rank);
  if (text.empty()) {
    MPI_Finalize();
    if (error) std::rethrow_exception(error);
    return report;
  }

  // Every rank keeps its runs' own files (checkpoints, artifacts) under the same folder name:
  // a kind whose runs read another run's artifacts needs a shared file system across machines.
  // The other ranks have the config only from the broadcast, so their context comes after it.
  if (rank != 0) config = parse_sweep_config(nlohmann::json::parse(text), config_path);
  const RunContext ctx{threads_per_run(config, options, local_ranks(world)),
                       options.out.empty() ? output_dir(config) : options.out, ""};
  if (rank != 0) {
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
