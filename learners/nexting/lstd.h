#pragma once
// LSTD(lambda) for linear predictions over binary features: the offline least-squares fixed
// point theta = A^-1 b of a recorded stream, with
//   A = sum_t e_t (phi_t - gamma phi_{t+1})^T,  b = sum_t e_t c_{t+1},  e_t = gamma lambda e_{t-1}
//   + phi_t
// (accumulating traces, no bootstrap past a terminal, traces cleared at an episode's end).
// A is kept sparse and solved with UMFPACK. Meant for reference values of small and medium
// problems: the cost of a step grows with the number of features with a live trace.

#include <cstdint>
#include <span>
#include <unordered_map>
#include <vector>

#include "learners/nexting/td_lambda.h"

namespace shoal {

class Lstd {
 public:
  // Throws ConfigError for gamma outside [0, 1), lambda outside [0, 1], num_features < 1.
  Lstd(int64_t num_features, double gamma, double lambda);

  // One transition (distinct indices in [0, n); InvalidArgument otherwise). Skip is ignored.
  void add(std::span<const int32_t> active, double cumulant, std::span<const int32_t> next_active,
           TdTransition kind);

  // theta with (A + ridge I) theta = b. Throws Error when the system is singular (e.g. a
  // feature never seen and ridge 0).
  std::vector<double> solve(double ridge = 0.0) const;

  struct Entry {
    int64_t row, col;
    double value;
  };
  // The accumulated A as entries (any order) and b, for cross-checks.
  std::vector<Entry> a_entries() const;
  const std::vector<double>& b() const { return b_; }
  int64_t num_features() const { return n_; }

 private:
  void check(const char* what, std::span<const int32_t> indices) const;

  int64_t n_;
  double gamma_, lambda_;
  std::unordered_map<int64_t, double> a_;  // key row * n + col
  std::vector<double> b_;                  // (n)
  std::vector<double> trace_;              // (n)
  std::vector<int32_t> live_;              // indices with a non-zero trace this episode
  std::vector<uint8_t> is_live_;           // (n)
};

}  // namespace shoal
