#include "learners/nexting/lstd.h"

#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>
#include <string>

#include "core/error.h"

namespace shoal {

Lstd::Lstd(int64_t num_features, double gamma, double lambda)
    : n_(num_features), gamma_(gamma), lambda_(lambda) {
  if (num_features < 1)
    throw ConfigError("Lstd: num_features = " + std::to_string(num_features) + " must be >= 1");
  if (!(gamma >= 0.0 && gamma < 1.0))
    throw ConfigError("Lstd: gamma = " + std::to_string(gamma) + " is outside [0, 1)");
  if (!(lambda >= 0.0 && lambda <= 1.0))
    throw ConfigError("Lstd: lambda = " + std::to_string(lambda) + " is outside [0, 1]");
  b_.assign(n_, 0.0);
  trace_.assign(n_, 0.0);
  is_live_.assign(n_, 0);
}

void Lstd::check(const char* what, std::span<const int32_t> indices) const {
  for (std::size_t k = 0; k < indices.size(); ++k) {
    if (indices[k] < 0 || indices[k] >= n_)
      throw InvalidArgument(std::string("Lstd::add: ") + what + " feature index " +
                            std::to_string(indices[k]) + " is outside [0, " + std::to_string(n_) +
                            ")");
    for (std::size_t l = 0; l < k; ++l)
      if (indices[l] == indices[k])
        throw InvalidArgument(std::string("Lstd::add: ") + what + " feature index " +
                              std::to_string(indices[k]) + " appears twice");
  }
}

void Lstd::add(std::span<const int32_t> active, double cumulant,
               std::span<const int32_t> next_active, TdTransition kind) {
  if (kind == TdTransition::Skip) return;
  check("active", active);
  check("next_active", next_active);

  // e_t = gamma lambda e_{t-1} + phi_t over the features with a live trace.
  const double decay = gamma_ * lambda_;
  for (int32_t i : live_) trace_[i] *= decay;
  for (int32_t a : active) {
    trace_[a] += 1.0;
    if (!is_live_[a]) {
      is_live_[a] = 1;
      live_.push_back(a);
    }
  }

  // A += e (phi - gamma phi')^T and b += e c.
  const bool bootstrap = kind != TdTransition::Terminal;
  for (int32_t i : live_) {
    const double z = trace_[i];
    for (int32_t a : active) a_[i * n_ + a] += z;
    if (bootstrap)
      for (int32_t c : next_active) a_[i * n_ + c] -= gamma_ * z;
    b_[i] += z * cumulant;
  }

  // The episode's end clears the traces.
  if (kind != TdTransition::Continue) {
    for (int32_t i : live_) {
      trace_[i] = 0.0;
      is_live_[i] = 0;
    }
    live_.clear();
  }
}

std::vector<Lstd::Entry> Lstd::a_entries() const {
  std::vector<Entry> out;
  out.reserve(a_.size());
  for (const auto& [key, value] : a_) out.push_back({key / n_, key % n_, value});
  return out;
}

std::vector<double> Lstd::solve(double ridge) const {
  // Assemble A (+ ridge I) in compressed column form and factor it with UMFPACK.
  std::vector<Eigen::Triplet<double>> t;
  t.reserve(a_.size() + static_cast<std::size_t>(n_));
  for (const auto& [key, value] : a_) t.emplace_back(key / n_, key % n_, value);
  if (ridge != 0.0)
    for (int64_t i = 0; i < n_; ++i) t.emplace_back(i, i, ridge);
  Eigen::SparseMatrix<double> a(n_, n_);
  a.setFromTriplets(t.begin(), t.end());
  a.makeCompressed();
  Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
  lu.compute(a);
  if (lu.info() != Eigen::Success)
    throw Error("Lstd::solve: A is singular (ridge = " + std::to_string(ridge) +
                "); were all features seen?");
  const Eigen::VectorXd x = lu.solve(Eigen::Map<const Eigen::VectorXd>(b_.data(), n_));
  return {x.data(), x.data() + x.size()};
}

}  // namespace shoal
