#include "learners/nexting/feature_check.h"

#include <string>

#include "core/error.h"

namespace shoal {

void FeatureChecker::check(const char* what, std::span<const int32_t> indices, int32_t m) {
  const int64_t n = static_cast<int64_t>(stamp_.size());
  const int64_t rows = static_cast<int64_t>(indices.size()) / m;
  for (int64_t r = 0; r < rows; ++r) {
    // A fresh generation per row marks which indices this row has used.
    if (++generation_ == 0) {
      std::fill(stamp_.begin(), stamp_.end(), 0u);
      generation_ = 1;
    }
    for (int32_t k = 0; k < m; ++k) {
      const int32_t j = indices[r * m + k];
      if (j < 0 || j >= n)
        throw InvalidArgument(std::string(what) + ": feature index " + std::to_string(j) +
                              " (row " + std::to_string(r) + ", position " + std::to_string(k) +
                              ") is outside [0, " + std::to_string(n) + ")");
      if (stamp_[j] == generation_)
        throw InvalidArgument(std::string(what) + ": feature index " + std::to_string(j) +
                              " appears twice in row " + std::to_string(r) +
                              "; active features must be distinct");
      stamp_[j] = generation_;
    }
  }
}

float* thread_feature_row(int64_t n) {
  thread_local std::vector<float> row;
  if (static_cast<int64_t>(row.size()) < n) row.assign(n, 0.0f);
  return row.data();
}

}  // namespace shoal
