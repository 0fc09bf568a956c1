#pragma once
// An A3C model bound to an env: the parameter layout, the policy, the optional ICM, and the
// conversion of the env's observation rows into network input columns.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>

#include "batch_envs/env_spec.h"
#include "learners/a3c/a3c_config.h"
#include "learners/a3c/networks.h"

namespace shoal::a3c {

class A3cModel {
 public:
  // spec: the env's spec (pixels (S, S, stack) uint8 -> Conv; grid (rows*cols + 2) or symbolic
  // (rows*cols + 7) -> Mlp).
  // ConfigError when the encoder does not fit the observation; `rows`/`cols` give the grid map
  // size (the grid obs does not carry it).
  A3cModel(const A3cConfig& cfg, const EnvSpec& spec, std::int64_t rows, std::int64_t cols);

  const nn::ParamLayout& layout() const { return layout_; }
  // The policy's parameters are [0, policy_size()) of the layout, the ICM's the rest.
  std::int64_t policy_size() const { return policy_size_; }
  PolicyNet& policy() { return *policy_; }
  IcmNet* icm() { return icm_.get(); }
  std::int64_t input_size() const { return input_size_; }
  std::int64_t num_actions() const { return num_actions_; }
  std::size_t obs_row_bytes() const { return row_bytes_; }
  // The initial parameters for a seed (policy and ICM).
  std::vector<float> initial_params(std::uint64_t seed) const;
  // Observation row (obs_row_bytes() bytes) -> one input column (input_size() floats).
  void encode(const std::byte* row, float* column) const;
  // Multiply-adds of one trained agent step (acting forward, training backward of the policy,
  // ICM forward + backward over one transition), counting a backward pass as 2 forwards.
  double macs_per_trained_step() const;

 private:
  nn::ParamLayout layout_;
  enum class Input { Pixels, Grid, Symbolic, Egocentric } input_ = Input::Pixels;
  nn::ImageShape image_;
  std::int64_t rows_ = 0, cols_ = 0, input_size_ = 0, num_actions_ = 0, policy_size_ = 0;
  std::size_t row_bytes_ = 0;
  std::unique_ptr<PolicyNet> policy_;
  std::unique_ptr<IcmNet> icm_;
};

// Builds the env of a config (for its spec and grid size) and the model; the shared step of
// trainer, evaluation and heat maps.
std::unique_ptr<A3cModel> make_model(const A3cConfig& cfg);

}  // namespace shoal::a3c
