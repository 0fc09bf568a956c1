#pragma once
// Exact values of a finite MDP under a fixed policy: v = (I - gamma P)^-1 r, one sparse LU solve
// per discount. The symbolic analysis of the sparsity pattern (UMFPACK, through Eigen's
// UmfPackLU) is done once; each discount costs one numeric factorization and one solve.

#include <cstdint>
#include <memory>
#include <span>
#include <vector>

namespace shoal {

// The Markov reward process an MDP becomes under a fixed policy.
struct PolicyMdp {
  struct Transition {
    int32_t from, to;
    double probability;
  };
  int32_t num_states = 0;
  std::vector<Transition> transitions;  // entries of P; a terminal state has none
  std::vector<double> reward;           // (S) expected reward of the transition leaving s
};

// Throws InvalidArgument on a state index out of range, a negative probability, a row of P
// that sums to more than 1 (+1e-9), or a reward vector of the wrong length.
void validate(const PolicyMdp& mdp);

class DiscountedValueSolver {
 public:
  // Builds the pattern of I - gamma P (diagonal included) and analyses it once.
  explicit DiscountedValueSolver(const PolicyMdp& mdp);
  ~DiscountedValueSolver();
  DiscountedValueSolver(const DiscountedValueSolver&) = delete;
  DiscountedValueSolver& operator=(const DiscountedValueSolver&) = delete;

  // v for one discount in [0, 1]; gamma = 1 needs every state to reach a terminal. Throws
  // InvalidArgument for gamma outside [0, 1], Error if the factorization fails (singular).
  std::vector<double> solve(double gamma);

  int numeric_factorizations() const { return factorizations_; }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  int factorizations_ = 0;
};

// One exact value vector per discount.
std::vector<std::vector<double>> exact_values(const PolicyMdp& mdp, std::span<const double> gammas);

}  // namespace shoal
