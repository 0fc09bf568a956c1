#pragma once
// Boundary checks of sparse binary feature batches, and the per-thread dense feature row the
// TD kernels read.

#include <cstdint>
#include <span>
#include <vector>

namespace shoal {

// Validates rows of active feature indices: every index in [0, n) and distinct within its row.
// Reuses a stamp buffer so that a check allocates nothing after the first call.
class FeatureChecker {
 public:
  explicit FeatureChecker(int64_t num_features) : stamp_(num_features, 0) {}
  // Throws InvalidArgument naming `what`, the row, the position and the bad index.
  void check(const char* what, std::span<const int32_t> indices, int32_t num_active);

 private:
  std::vector<uint32_t> stamp_;
  uint32_t generation_ = 0;
};

// A dense row of n floats owned by the calling thread, all zero between uses: set the active
// entries to 1, run the kernel, set them back to 0.
float* thread_feature_row(int64_t n);

// Sets (value 1) or clears (value 0) the active entries of a dense feature row.
inline void scatter_features(float* phi, const int32_t* active, int32_t m, float value) {
  for (int32_t i = 0; i < m; ++i) phi[active[i]] = value;
}

}  // namespace shoal
