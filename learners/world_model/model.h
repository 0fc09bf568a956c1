#pragma once
// The reward-prediction world model of the thesis "Learning Environment Simulators
// from Sparse Signals" (docs/world_model.md): encoder E, transition T, goal head G,
// and the masked multi-step sequence loss with its gradient.
//
//   E: 28x28x1 -> 3 x [conv 32, 5x5, stride 2, SAME, ELU] (14, 7, 4) -> linear -> latent (128)
//   T: GRU(hidden = latent) on the one-hot action; the initial hidden state is E(o_t)
//   G: concat(latent, E(goal image)) -> 256 ELU -> 1 logit (sigmoid = P(goal reached))
//
// All parameters live in one flat array (nn::ParamLayout) in the order E, T, G, so each module is
// one contiguous range. T's forward pass is the rollout kernel (rollout.h), shared with the
// planner and NMI evaluation; its backward pass is nn::GruCell::backward on the kernel's record.

#include <array>
#include <cstddef>
#include <cstdint>
#include <new>
#include <span>
#include <vector>

#include "core/parallel_for.h"
#include "learners/nn/conv2d.h"
#include "learners/nn/conv_direct.h"
#include "learners/nn/gru.h"
#include "learners/nn/linear.h"
#include "learners/nn/tensor.h"
#include "learners/world_model/rollout.h"

namespace shoal::wm {

// Parameter and gradient arrays start on a cache line: the layout's tensor offsets are multiples
// of 16 floats, so every tensor is then 64-byte aligned, and Eigen's kernels take the same
// (aligned) code paths for every copy of the array. With a plain std::vector the alignment would
// vary between allocations and the last bits of some products with it.
template <class T>
struct CacheAlignedAllocator {
  using value_type = T;
  CacheAlignedAllocator() = default;
  template <class U>
  CacheAlignedAllocator(const CacheAlignedAllocator<U>&) {}
  T* allocate(std::size_t n) {
    return static_cast<T*>(::operator new(n * sizeof(T), std::align_val_t(64)));
  }
  void deallocate(T* p, std::size_t) { ::operator delete(p, std::align_val_t(64)); }
  template <class U>
  bool operator==(const CacheAlignedAllocator<U>&) const {
    return true;
  }
};
using ParamVector = std::vector<float, CacheAlignedAllocator<float>>;

struct ModelShape {
  std::int64_t num_actions = 4;
  std::int64_t latent = 128;
  std::int64_t channels = 32;
  std::int64_t goal_hidden = 256;
};

// A batch of subsequences, padded to `steps` transitions. Per sequence b and step j (1-based):
// obs[b * (steps + 1) + j] is the image id of o_{t+j} (j = 0 the start; -1 where padded),
// actions[b * steps + j - 1] the action taken before it, goal[b * steps + j - 1] = 1 when o_{t+j}
// is the goal state, weight[...] 1 for a real step and 0 for padding. Real steps are a prefix.
struct SequenceBatch {
  std::int64_t size = 0, steps = 0;
  std::vector<std::int32_t> obs, goal_image, actions;
  std::vector<float> goal, weight;
  void resize(std::int64_t n, std::int64_t h);
  // Number of real steps of the whole batch.
  std::int64_t valid_steps() const;
};

struct LossOptions {
  float lambda_c = 1.0f;
  bool stop_gradient = false;
};

// The loss of part of a batch and its pieces (each already weighted and normalised).
struct LossParts {
  double goal_bce = 0, consistency = 0;
  double total() const { return goal_bce + consistency; }
};

// Scratch of one encoder pass (reused between calls; one per thread).
struct EncoderCache {
  std::int64_t n = 0;  // images of the last encode; x and a1-a3 hold them, padded (see encode)
  nn::Matrix x, a1, a2, a3, z;       // the input and every layer's output, (size x images)
  nn::Matrix y1, y2, y3;             // one group's layer outputs (an image, or an im2col block)
  nn::Matrix cols, dcols;            // im2col path: one block's im2col matrix and its gradient
  nn::Matrix d3, d2, d1;             // d3: (a3 size x images); d2, d1: one group's
  std::array<nn::ConvScratch, 3> s;  // direct path: each layer's buffers
};

// Scratch of one sequence-loss evaluation (one per thread).
struct LossWorkspace {
  EncoderCache enc;
  nn::Matrix dz, gin, g_hidden, logits, dlogits, dg_hidden, dgin, targets, pred, cons_target, dpred,
      dtarget, dh, dh_prev;
  std::vector<nn::GruStep> steps;
  std::vector<float> weights, cons_weights;
  std::vector<std::int64_t> obs_col, goal_col;
  RolloutScratch rollout;
};

// The kernels of E's convolutions.
enum class ConvKernels {
  // The direct kernels (nn/conv_direct.h) on every layer whose shape they take (channels 8, 16,
  // 24 or 32), im2col + GEMM (nn::Conv2d) on the others.
  Auto,
  // im2col + GEMM on every layer: the reference the tests hold the direct kernels to.
  Im2col,
};

class WorldModel {
 public:
  explicit WorldModel(const ModelShape& shape, ConvKernels kernels = ConvKernels::Auto);

  const ModelShape& shape() const { return shape_; }
  const nn::ParamLayout& layout() const { return layout_; }
  std::int64_t num_params() const { return layout_.size(); }
  // Parameter ranges of the three modules inside the flat array: [begin, end).
  std::int64_t encoder_end() const { return encoder_end_; }
  std::int64_t transition_end() const { return transition_end_; }
  const nn::GruCell& gru() const { return gru_; }
  const nn::Linear& goal_fc1() const { return g1_; }
  const nn::Linear& goal_fc2() const { return g2_; }
  // Whether conv layer k (0-2) runs on the direct kernels (else im2col + GEMM).
  bool direct_conv(int k) const { return direct_[k]; }

  // Glorot initialisation from a seed (the same seed gives the same parameters).
  void init(std::span<float> params, std::uint64_t seed) const;

  // E on n images (28x28 uint8 rows, pixel / 255) -> latents (latent x n), written to out.
  void encode(const float* params, const std::uint8_t* const* images, std::int64_t n, float* out,
              EncoderCache& cache) const;
  // The same for many images, split into fixed chunks across threads.
  void encode_parallel(const float* params, const std::uint8_t* const* images, std::int64_t n,
                       float* out, const ParallelConfig& parallel) const;
  // Backward of the last encode on `cache`: dz (latent x n) -> d loss / d E's parameters, added
  // to grads.
  void encoder_backward(const float* params, EncoderCache& cache, const nn::Matrix& dz,
                        float* grads) const;
  // Floating-point operations of E per image, counted from the layer shapes (a multiply-add is
  // two): the forward pass, and the backward pass (weight gradients of every layer, input
  // gradients of every layer but the first).
  struct EncoderFlops {
    double forward = 0, backward = 0;
  };
  EncoderFlops encoder_flops() const;

  // The loss of sequences [begin, end) of `batch`, each real step weighted by `norm`
  // (1 / valid steps of the whole batch gives the batch mean). Accumulates d loss / d params
  // into grads when it is not null. `pixels` holds the images by id (28x28 each).
  LossParts sequence_loss(const float* params, const std::uint8_t* pixels,
                          const SequenceBatch& batch, std::int64_t begin, std::int64_t end,
                          float norm, const LossOptions& options, float* grads,
                          LossWorkspace& ws) const;

 private:
  // The stages of sequence_loss, over sequences [begin, begin + n) of a batch and their first
  // h steps (the chunk's longest real prefix).
  struct LossChunk {
    const SequenceBatch& batch;
    std::int64_t begin, n, h;
  };
  void encode_chunk(const float* params, const std::uint8_t* pixels, const LossChunk& chunk,
                    LossWorkspace& ws) const;
  void transition_forward(const float* params, const LossChunk& chunk, LossWorkspace& ws) const;
  void gather_head_inputs(const LossChunk& chunk, float norm, const LossOptions& options,
                          LossWorkspace& ws) const;
  LossParts head_losses(const float* params, const LossOptions& options, bool want_grads,
                        LossWorkspace& ws) const;
  void backward(const float* params, const LossChunk& chunk, const LossOptions& options,
                float* grads, LossWorkspace& ws) const;
  // Conv layer k on the kernels chosen for it: forward followed by ELU, and backward (the
  // gradient reaching its output, already through ELU).
  const nn::Conv2d& conv(int k) const;
  void conv_elu_forward(int k, const float* params, const nn::ConstRef& x, nn::Matrix& y,
                        EncoderCache& c) const;
  void conv_backward(int k, const float* params, const nn::ConstRef& x, const nn::ConstRef& dy,
                     float* grads, nn::Matrix* dx, EncoderCache& c) const;
  // Images per group of encode: one when every layer is direct, else an im2col block.
  std::int64_t encode_group() const;

  ModelShape shape_;
  nn::ParamLayout layout_;
  nn::Conv2d c1_, c2_, c3_;
  std::array<bool, 3> direct_;
  nn::Linear fc_;
  std::int64_t encoder_end_;
  nn::GruCell gru_;
  std::int64_t transition_end_;
  nn::Linear g1_, g2_;
};

}  // namespace shoal::wm
