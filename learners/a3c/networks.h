#pragma once
// The A3C policy and the ICM (Pathak et al. 2017, noreward-rl; docs/a3c.md) on top of learners/nn.
//
// Both models register their tensors in ONE ParamLayout (policy first, then ICM), so a worker's
// gradient, the shared parameters, the Adam moments and a checkpoint are each one flat array.
// The policy loss only writes policy gradients and the predictor loss only ICM gradients: the
// ICM has its own encoder, so no predictor gradient reaches the policy.
//
// Inputs are columns: pixels as 42 x 42 x 4 HWC floats in [0, 1] (nn::ImageShape order), grid
// as the one-hot features of grid_features().

#include <cstdint>
#include <memory>
#include <optional>
#include <span>
#include <vector>

#include "learners/a3c/a3c_config.h"
#include "learners/nn/conv2d.h"
#include "learners/nn/conv_direct.h"
#include "learners/nn/linear.h"
#include "learners/nn/lstm.h"
#include "learners/nn/packed_gemm.h"
#include "learners/nn/tensor.h"

namespace shoal::a3c {

// What an encoder keeps from forward for backward.
struct EncoderCache {
  std::vector<nn::Matrix> out;  // each layer's output after its ELU; out.back() = features
};

// 4 x [conv 32 3x3 stride 2 SAME, ELU] -> flatten (Conv), or dense + ELU (Mlp). The conv layers
// run the direct kernels of nn/conv_direct.h: backward reads each layer's input from the cache
// (x, then the outputs) instead of im2col matrices. Forward and backward keep scratch buffers in
// the net: one thread uses a net at a time (each worker owns its model).
class EncoderNet {
 public:
  EncoderNet(nn::ParamLayout& layout, const std::string& name, Encoder kind,
             std::int64_t input_size, nn::ImageShape image, std::int64_t mlp_hidden);
  std::int64_t input_size() const { return input_size_; }
  std::int64_t feature_size() const { return feature_size_; }
  // packed: the MLP's weight is taken from the last pack_weights (the conv encoder ignores it).
  void forward(const float* params, const nn::ConstRef& x, EncoderCache& cache,
               bool packed = false) const;
  // Packs the MLP's weight for GEMM once (nn::PackedLhs), for forward passes of a few columns
  // with these parameters; call it again whenever they change. The conv encoder has nothing to
  // pack.
  void pack_weights(const float* params) const;
  // dfeat: gradient at cache.out.back() (it is overwritten as scratch).
  void backward(const float* params, const nn::ConstRef& x, EncoderCache& cache, nn::Matrix& dfeat,
                float* grads) const;
  void init(std::span<float> params, std::uint64_t seed) const;
  // Multiply-adds of one sample's forward pass.
  double forward_macs() const;

 private:
  Encoder kind_;
  std::int64_t input_size_, feature_size_;
  std::vector<nn::Conv2d> convs_;
  std::vector<nn::Linear> dense_;
  mutable nn::PackedLhs packed_;
  mutable std::vector<nn::Matrix> dxs_;
  mutable std::vector<nn::ConvScratch> scratch_;  // one per conv layer
};

// Per-step policy activations (B columns).
struct PolicyCache {
  EncoderCache enc;
  nn::LstmStep lstm;  // LSTM core only
  nn::Matrix hidden;  // core output (hidden x B): ELU of the linear core, or the LSTM's h
  nn::Matrix logits, log_probs, value;  // (A x B), (A x B), (1 x B)
};

// encoder -> core (linear `hidden` ELU, or LSTM `hidden`) -> value (normc 1.0) and logits
// (normc 0.01).
class PolicyNet {
 public:
  PolicyNet(nn::ParamLayout& layout, const A3cConfig& cfg, std::int64_t input_size,
            nn::ImageShape image, std::int64_t num_actions);
  std::int64_t num_actions() const { return num_actions_; }
  bool recurrent() const { return lstm_.has_value(); }
  std::int64_t hidden() const { return hidden_; }
  // LSTM: h_prev and c_prev (hidden x B) are the state before this step (zeros at an episode
  // start; the new state is cache.lstm.h / .c). The feed-forward core ignores them (may be null).
  // packed: the encoder uses the weight of the last pack_acting (the acting pass).
  void forward(const float* params, const nn::ConstRef& x, PolicyCache& cache,
               const nn::Matrix* h_prev = nullptr, const nn::Matrix* c_prev = nullptr,
               bool packed = false) const;
  // Packs the encoder's weight for the acting pass's forward passes with these parameters.
  void pack_acting(const float* params) const { encoder_.pack_weights(params); }
  // dlogits (A x B) and dvalue (1 x B) are the loss gradients at the heads' outputs; they are
  // consumed as scratch. LSTM: dh_carry / dc_carry hold on entry the gradient reaching this
  // step's h and c from the next step (zeros for the last step) and on return the gradient at
  // h_prev and c_prev (back-propagation through time, step by step in reverse order).
  void backward(const float* params, const nn::ConstRef& x, PolicyCache& cache, nn::Matrix& dlogits,
                nn::Matrix& dvalue, float* grads, nn::Matrix* dh_carry = nullptr,
                nn::Matrix* dc_carry = nullptr) const;
  void init(std::span<float> params, std::uint64_t seed) const;
  double forward_macs() const;

 private:
  std::int64_t num_actions_, hidden_;
  EncoderNet encoder_;
  std::optional<nn::Linear> core_;
  std::optional<nn::LstmCell> lstm_;
  nn::Linear value_, logits_;
  mutable nn::Matrix dhidden_, dhidden2_, dfeat_, dh_prev_, dc_prev_;
};

// Concatenates the caches of consecutive feed-forward steps of B columns each into one cache of
// steps.size() * B columns, step-major, as if one forward pass had seen every step: the
// feed-forward policy's backward pass over a rollout is then one batched pass (its GEMMs see the
// whole rollout instead of B columns at a time). `all` keeps its storage when the shapes repeat.
// InvalidArgument for no steps, an LSTM step or steps of different shapes.
void gather_caches(std::span<const PolicyCache> steps, PolicyCache& all);

// The result of the ICM over a batch of transitions.
struct IcmOutput {
  double inverse_loss = 0;       // mean cross-entropy of the predicted action
  double forward_loss = 0;       // mean 1/2 ||f - phi2||^2
  std::vector<float> intrinsic;  // per transition: eta * 1/2 ||f - phi2||^2
};

// Inverse: [phi1; phi2] -> icm_hidden ReLU -> A logits. Forward: [phi1; onehot a] -> icm_hidden
// ReLU -> feature size. Loss weight * ((1 - beta) L_inv + beta L_fwd).
class IcmNet {
 public:
  IcmNet(nn::ParamLayout& layout, const A3cConfig& cfg, std::int64_t input_size,
         nn::ImageShape image, std::int64_t num_actions);
  // Observations are the columns of `obs`; transition k goes from column first[k] to column
  // second[k] with action actions[k]. With grads null only the losses and the intrinsic rewards
  // are computed; otherwise the gradient of the predictor loss is accumulated into grads.
  IcmOutput run(const float* params, const nn::ConstRef& obs, std::span<const std::int64_t> first,
                std::span<const std::int64_t> second, std::span<const std::int32_t> actions,
                float* grads);
  void init(std::span<float> params, std::uint64_t seed) const;
  // Multiply-adds per transition of the heads (forward), and of one encoder pass per sample.
  double head_macs() const;
  double encoder_macs() const { return encoder_.forward_macs(); }

 private:
  std::int64_t num_actions_;
  double eta_, beta_, weight_;
  EncoderNet encoder_;
  nn::Linear inv1_, inv2_, fwd1_, fwd2_;
  EncoderCache enc_;
  nn::Matrix in_inv_, h_inv_, logits_inv_, dlogits_, in_fwd_, h_fwd_, pred_, dpred_, dh_, dx_,
      dfeat_;
};

// One-hot grid features of a MonsterKong `grid` observation row (rows*cols codes, then the
// player's row and column): 6 planes of rows*cols (wall, ladder, fire, monster, princess,
// player), plane-major.
void grid_features(const std::uint8_t* row, std::int64_t rows, std::int64_t cols, float* out);
inline std::int64_t grid_feature_size(std::int64_t rows, std::int64_t cols) {
  return 6 * rows * cols;
}

// Features of a MonsterKong `symbolic` observation row (grid's codes, then the player's cell,
// sub-cell offset, speed and flags; envs/monster_kong/symbolic.h): grid_features() of the
// codes and cell, then 5 scalars: x and y offsets / 30 (in [0, 1)), speed / 8 (in [-1, 1]),
// jumping, on-ladder.
void symbolic_features(const std::uint8_t* row, std::int64_t rows, std::int64_t cols, float* out);
inline std::int64_t symbolic_feature_size(std::int64_t rows, std::int64_t cols) {
  return grid_feature_size(rows, cols) + 5;
}

// Egocentric features of a MonsterKong `symbolic` row (docs/generalization.md): the map
// re-centred on the player's cell, so that a feature means "a ladder two cells to my right"
// on every level rather than "a ladder at column 11" on one. 5 planes (wall, ladder, fire,
// monster, princess) over a window of kKongEgoRows x (2 cols - 1) cells, the player at its
// centre, cells off the map reading as wall; then symbolic_features' 5 scalars and the
// princess's offset from the player (rows / rows, columns / cols), which stays visible when
// she is outside the window.
inline constexpr std::int64_t kKongEgoHalfRows = 8;
void egocentric_features(const std::uint8_t* row, std::int64_t rows, std::int64_t cols, float* out);
inline std::int64_t egocentric_feature_size(std::int64_t /*rows*/, std::int64_t cols) {
  return 5 * (2 * kKongEgoHalfRows + 1) * (2 * cols - 1) + 7;
}

// Pixels (uint8 CHW stack) -> one HWC float column in [0, 1].
void pixels_to_hwc(const std::uint8_t* chw, nn::ImageShape shape, float* hwc);

}  // namespace shoal::a3c
