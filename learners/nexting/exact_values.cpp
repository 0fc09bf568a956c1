#include "learners/nexting/exact_values.h"

#include <Eigen/Sparse>
#include <Eigen/UmfPackSupport>
#include <string>

#include "core/error.h"

namespace shoal {

void validate(const PolicyMdp& mdp) {
  const int32_t S = mdp.num_states;
  if (S < 1) throw InvalidArgument("PolicyMdp: num_states = " + std::to_string(S) + " < 1");
  if (static_cast<int32_t>(mdp.reward.size()) != S)
    throw InvalidArgument("PolicyMdp: reward has length " + std::to_string(mdp.reward.size()) +
                          ", expected num_states = " + std::to_string(S));
  std::vector<double> row_sum(S, 0.0);
  for (const auto& t : mdp.transitions) {
    if (t.from < 0 || t.from >= S || t.to < 0 || t.to >= S)
      throw InvalidArgument("PolicyMdp: transition " + std::to_string(t.from) + " -> " +
                            std::to_string(t.to) + " has a state outside [0, " + std::to_string(S) +
                            ")");
    if (!(t.probability >= 0.0))
      throw InvalidArgument("PolicyMdp: transition " + std::to_string(t.from) + " -> " +
                            std::to_string(t.to) + " has probability " +
                            std::to_string(t.probability) + " < 0");
    row_sum[t.from] += t.probability;
  }
  for (int32_t s = 0; s < S; ++s)
    if (row_sum[s] > 1.0 + 1e-9)
      throw InvalidArgument("PolicyMdp: the transitions out of state " + std::to_string(s) +
                            " sum to " + std::to_string(row_sum[s]) + " > 1");
}

struct DiscountedValueSolver::Impl {
  Eigen::SparseMatrix<double> a;             // I - gamma P, fixed pattern
  std::vector<double> identity, transition;  // per stored entry: I and P values
  Eigen::VectorXd reward;
  Eigen::UmfPackLU<Eigen::SparseMatrix<double>> lu;
};

DiscountedValueSolver::DiscountedValueSolver(const PolicyMdp& mdp) : impl_(new Impl) {
  validate(mdp);
  const int32_t S = mdp.num_states;

  // The pattern: every P entry plus the diagonal. Two matrices of one pattern carry the values
  // of I and P entry by entry, so a new gamma only rewrites the values.
  using Triplet = Eigen::Triplet<double>;
  std::vector<Triplet> p_entries, i_entries;
  for (const auto& t : mdp.transitions) {
    p_entries.emplace_back(t.from, t.to, t.probability);
    i_entries.emplace_back(t.from, t.to, 0.0);
  }
  for (int32_t s = 0; s < S; ++s) {
    p_entries.emplace_back(s, s, 0.0);
    i_entries.emplace_back(s, s, 1.0);
  }
  Eigen::SparseMatrix<double> p(S, S), eye(S, S);
  p.setFromTriplets(p_entries.begin(), p_entries.end());
  eye.setFromTriplets(i_entries.begin(), i_entries.end());
  p.makeCompressed();
  eye.makeCompressed();
  impl_->transition.assign(p.valuePtr(), p.valuePtr() + p.nonZeros());
  impl_->identity.assign(eye.valuePtr(), eye.valuePtr() + eye.nonZeros());
  impl_->a = eye;
  impl_->reward = Eigen::Map<const Eigen::VectorXd>(mdp.reward.data(), S);

  // Symbolic analysis once per pattern.
  impl_->lu.analyzePattern(impl_->a);
}

DiscountedValueSolver::~DiscountedValueSolver() = default;

std::vector<double> DiscountedValueSolver::solve(double gamma) {
  if (!(gamma >= 0.0 && gamma <= 1.0))
    throw InvalidArgument("DiscountedValueSolver::solve: gamma = " + std::to_string(gamma) +
                          " is outside [0, 1]");
  // Numeric factorization of I - gamma P on the analysed pattern, then one solve.
  double* values = impl_->a.valuePtr();
  for (std::size_t k = 0; k < impl_->identity.size(); ++k)
    values[k] = impl_->identity[k] - gamma * impl_->transition[k];
  impl_->lu.factorize(impl_->a);
  ++factorizations_;
  if (impl_->lu.info() != Eigen::Success)
    throw Error("DiscountedValueSolver: I - gamma P is singular for gamma = " +
                std::to_string(gamma) + " (a recurrent class without discounting?)");
  const Eigen::VectorXd v = impl_->lu.solve(impl_->reward);
  return {v.data(), v.data() + v.size()};
}

std::vector<std::vector<double>> exact_values(const PolicyMdp& mdp,
                                              std::span<const double> gammas) {
  DiscountedValueSolver solver(mdp);
  std::vector<std::vector<double>> out;
  for (double g : gammas) out.push_back(solver.solve(g));
  return out;
}

}  // namespace shoal
