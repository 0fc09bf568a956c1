#pragma once
// Terminal progress of a sweep: runs done / total, failures, elapsed time and ETA, on stderr.

#include <chrono>
#include <cstdint>
#include <string>

namespace shoal::sweep {

class Progress {
 public:
  // total runs of the sweep, of which `skipped` were already stored. Silent when !enabled.
  Progress(int64_t total, int64_t skipped, bool enabled);
  // One run finished (ok) or failed; redraws the line (a tty) or prints one (a log).
  void finished(bool ok);
  void close();  // ends the line on a tty
  double elapsed_s() const;
  int64_t executed() const { return executed_; }
  int64_t failed() const { return failed_; }

 private:
  void draw();
  int64_t total_, skipped_, executed_ = 0, failed_ = 0;
  bool enabled_, tty_;
  std::chrono::steady_clock::time_point start_;
};

}  // namespace shoal::sweep
