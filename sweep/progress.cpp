#include "sweep/progress.h"

#include <unistd.h>

#include <cstdio>

namespace shoal::sweep {

Progress::Progress(int64_t total, int64_t skipped, bool enabled)
    : total_(total),
      skipped_(skipped),
      enabled_(enabled),
      tty_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {
  if (enabled_ && skipped_ > 0)
    std::fprintf(stderr, "[sweep] %lld of %lld runs already stored, skipping them\n",
                 static_cast<long long>(skipped_), static_cast<long long>(total_));
}

double Progress::elapsed_s() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

void Progress::finished(bool ok) {
  ++executed_;
  failed_ += ok ? 0 : 1;
  draw();
}

void Progress::draw() {
  if (!enabled_) return;
  const int64_t done = skipped_ + executed_;
  const double t = elapsed_s();
  // ETA from this session's rate: stored runs cost nothing.
  const double eta = executed_ > 0 ? t / executed_ * static_cast<double>(total_ - done) : 0.0;
  std::fprintf(stderr, "%s[sweep] %lld/%lld runs done (%lld failed), %.1f s elapsed, ETA %.1f s%s",
               tty_ ? "\r" : "", static_cast<long long>(done), static_cast<long long>(total_),
               static_cast<long long>(failed_), t, eta, tty_ ? "   " : "\n");
  std::fflush(stderr);
}

void Progress::close() {
  if (enabled_ && tty_ && executed_ > 0) std::fprintf(stderr, "\n");
}

}  // namespace shoal::sweep
