#pragma once
// Parameter initialisers. Every draw comes from a counter-based generator keyed by (seed, tensor
// index), so a model's initial parameters depend only on the seed and its layout, never on the
// order in which tensors are initialised or on the thread that does it.

#include <cstdint>
#include <span>

#include "core/rng.h"
#include "learners/nn/tensor.h"

namespace shoal::nn {

// A stream of standard normal and uniform draws for one tensor.
class InitRng {
 public:
  InitRng(std::uint64_t seed, std::uint32_t tensor_index);
  float uniform();  // in [0, 1)
  float normal();   // standard normal (Box-Muller)

 private:
  CounterRng rng_;
};

// All zeros (biases).
void init_zeros(std::span<float> params, const TensorInfo& t);
// A constant (e.g. a GRU gate bias of 1).
void init_constant(std::span<float> params, const TensorInfo& t, float value);
// "normc" of the A3C reference: each output unit's incoming weights (a row of the out x in
// weight) drawn N(0, 1) and scaled to norm `std`.
void init_normc(std::span<float> params, const TensorInfo& t, float std, std::uint64_t seed,
                std::uint32_t tensor_index);
// Glorot/Xavier uniform: U(-a, a), a = sqrt(6 / (fan_in + fan_out)).
void init_glorot_uniform(std::span<float> params, const TensorInfo& t, std::int64_t fan_in,
                         std::int64_t fan_out, std::uint64_t seed, std::uint32_t tensor_index);

}  // namespace shoal::nn
