#include "learners/world_model/model.h"

#include <algorithm>
#include <cstring>

#include "learners/nn/activations.h"
#include "learners/nn/losses.h"

namespace shoal::wm {
namespace {

constexpr std::int64_t kSide = 28;
constexpr std::int64_t kPixels = kSide * kSide;
constexpr std::int64_t kKernel = 5;
constexpr std::int64_t kStride = 2;
constexpr std::int64_t kEncodeChunk = 64;  // images per encoder call in encode_parallel
constexpr std::int64_t kEncodeBlock = 4;   // images per convolution block (see encode)

nn::ImageShape after_conv(nn::ImageShape in, std::int64_t channels) {
  return {(in.height + kStride - 1) / kStride, (in.width + kStride - 1) / kStride, channels};
}

}  // namespace

void SequenceBatch::resize(std::int64_t n, std::int64_t h) {
  size = n;
  steps = h;
  obs.assign(n * (h + 1), -1);
  goal_image.assign(n, 0);
  actions.assign(n * h, 0);
  goal.assign(n * h, 0.0f);
  weight.assign(n * h, 0.0f);
}

std::int64_t SequenceBatch::valid_steps() const {
  std::int64_t v = 0;
  for (float w : weight) v += w > 0;
  return v;
}

// Member initialisers run in declaration order, so each layer registers its tensors in turn:
// E's, then T's, then G's.
WorldModel::WorldModel(const ModelShape& s)
    : shape_(s),
      c1_(layout_, "enc.conv1", {kSide, kSide, 1}, s.channels, kKernel, kStride),
      c2_(layout_, "enc.conv2", after_conv({kSide, kSide, 1}, s.channels), s.channels, kKernel,
          kStride),
      c3_(layout_, "enc.conv3", after_conv(after_conv({kSide, kSide, 1}, s.channels), s.channels),
          s.channels, kKernel, kStride),
      fc_(layout_, "enc.fc", c3_.out_shape().size(), s.latent),
      encoder_end_(layout_.size()),
      gru_(layout_, "trans.gru", s.num_actions, s.latent),
      transition_end_(layout_.size()),
      g1_(layout_, "goal.fc1", 2 * s.latent, s.goal_hidden),
      g2_(layout_, "goal.fc2", s.goal_hidden, 1) {}

void WorldModel::init(std::span<float> params, std::uint64_t seed) const {
  std::fill(params.begin(), params.end(), 0.0f);
  c1_.init_glorot(params, seed);
  c2_.init_glorot(params, seed);
  c3_.init_glorot(params, seed);
  fc_.init_glorot(params, seed);
  gru_.init(params, seed);
  g1_.init_glorot(params, seed);
  g2_.init_glorot(params, seed);
}

// The convolutions run over blocks of kEncodeBlock images, each block through all three layers
// before the next: a block's im2col matrices (conv2's is 157 kB per image) and outputs then stay
// in the core's L2 cache, where an im2col of the whole batch would stream through memory twice
// (written, then packed by the GEMM). Only the layer outputs are kept for backward, which
// rebuilds each block's im2col matrix instead of reading a stored one back from memory. Two or
// four images per block measured fastest (docs/world_model.md); with 8 or 16 the backward pass's
// im2col and its gradient no longer fit in L2 together. Four, because then every GEMM's column
// count (196, 784 or 64 per block) is a multiple of Eigen's 4-column panels, and a last partial
// block is padded with blank images: an image's latent is then computed the same way wherever it
// sits in a batch (a panel's tail columns take another code path with other rounding), so plans
// and losses do not depend on how images are batched.
void WorldModel::encode(const float* params, const std::uint8_t* const* images, std::int64_t n,
                        float* out, EncoderCache& c) const {
  const std::int64_t padded = (n + kEncodeBlock - 1) / kEncodeBlock * kEncodeBlock;
  c.x.resize(kPixels, padded);
  for (std::int64_t b = 0; b < n; ++b)
    for (std::int64_t p = 0; p < kPixels; ++p)
      c.x(p, b) = static_cast<float>(images[b][p]) * (1.0f / 255.0f);
  c.x.rightCols(padded - n).setZero();
  c.a1.resize(c1_.out_shape().size(), padded);
  c.a2.resize(c2_.out_shape().size(), padded);
  c.a3.resize(c3_.out_shape().size(), padded);
  for (std::int64_t b0 = 0; b0 < padded; b0 += kEncodeBlock) {
    c1_.forward(params, c.x.middleCols(b0, kEncodeBlock), c.y, c.cols);
    nn::activate(nn::Activation::Elu, c.y);
    c.a1.middleCols(b0, kEncodeBlock) = c.y;
    c2_.forward(params, c.a1.middleCols(b0, kEncodeBlock), c.y, c.cols);
    nn::activate(nn::Activation::Elu, c.y);
    c.a2.middleCols(b0, kEncodeBlock) = c.y;
    c3_.forward(params, c.a2.middleCols(b0, kEncodeBlock), c.y, c.cols);
    nn::activate(nn::Activation::Elu, c.y);
    c.a3.middleCols(b0, kEncodeBlock) = c.y;
  }
  c.n = n;
  fc_.forward(params, c.a3.leftCols(n), c.z);
  if (out) std::memcpy(out, c.z.data(), sizeof(float) * shape_.latent * n);
}

void WorldModel::encode_parallel(const float* params, const std::uint8_t* const* images,
                                 std::int64_t n, float* out, const ParallelConfig& parallel) const {
  // Chunks of a fixed size, so a latent does not depend on the thread count.
  const std::int64_t chunks = (n + kEncodeChunk - 1) / kEncodeChunk;
  parallel_for(chunks, {parallel.threads, 1}, [&](std::int64_t begin, std::int64_t end) {
    EncoderCache cache;
    for (std::int64_t c = begin; c < end; ++c) {
      const std::int64_t b0 = c * kEncodeChunk, m = std::min(kEncodeChunk, n - b0);
      encode(params, images + b0, m, out + b0 * shape_.latent, cache);
    }
  });
}

WorldModel::EncoderFlops WorldModel::encoder_flops() const {
  const auto conv = [](const nn::Conv2d& c) {
    const nn::ImageShape o = c.out_shape();
    return 2.0 * static_cast<double>(c.weight().size()) * static_cast<double>(o.height * o.width);
  };
  const double c1 = conv(c1_), c2 = conv(c2_), c3 = conv(c3_);
  const double fc = 2.0 * static_cast<double>(fc_.weight().size());
  return {c1 + c2 + c3 + fc, (c1 + c2 + c3 + fc) + (c2 + c3 + fc)};
}

void WorldModel::encoder_backward(const float* params, EncoderCache& c, const nn::Matrix& dz,
                                  float* grads) const {
  const std::int64_t n = c.n, padded = c.x.cols();
  fc_.backward(params, c.a3.leftCols(n), dz, grads, &c.d3);
  nn::activation_backward(nn::Activation::Elu, c.a3.leftCols(n), c.d3);
  // The blank images of encode's padding get a zero gradient, so they add nothing.
  c.d3.conservativeResize(Eigen::NoChange, padded);
  c.d3.rightCols(padded - n).setZero();
  // Block by block, as in encode; the weight gradients add up over the blocks in order.
  for (std::int64_t b0 = 0; b0 < padded; b0 += kEncodeBlock) {
    c3_.im2col(c.a2.middleCols(b0, kEncodeBlock), c.cols);
    c3_.backward(params, c.cols, c.d3.middleCols(b0, kEncodeBlock), grads, &c.d2, c.dcols);
    nn::activation_backward(nn::Activation::Elu, c.a2.middleCols(b0, kEncodeBlock), c.d2);
    c2_.im2col(c.a1.middleCols(b0, kEncodeBlock), c.cols);
    c2_.backward(params, c.cols, c.d2, grads, &c.d1, c.dcols);
    nn::activation_backward(nn::Activation::Elu, c.a1.middleCols(b0, kEncodeBlock), c.d1);
    c1_.im2col(c.x.middleCols(b0, kEncodeBlock), c.cols);
    c1_.backward(params, c.cols, c.d1, grads, nullptr, c.dcols);
  }
}

LossParts WorldModel::sequence_loss(const float* params, const std::uint8_t* pixels,
                                    const SequenceBatch& batch, std::int64_t begin,
                                    std::int64_t end, float norm, const LossOptions& opt,
                                    float* grads, LossWorkspace& ws) const {
  const std::int64_t n = end - begin, hs = batch.steps;
  // Steps actually used by this chunk: the longest real prefix among its sequences.
  std::int64_t h = 0;
  for (std::int64_t b = begin; b < end; ++b)
    for (std::int64_t j = 0; j < hs; ++j)
      if (batch.weight[b * hs + j] > 0) h = std::max(h, j + 1);
  if (n <= 0 || h == 0) return {};

  const LossChunk chunk{batch, begin, n, h};
  encode_chunk(params, pixels, chunk, ws);
  transition_forward(params, chunk, ws);
  gather_head_inputs(chunk, norm, opt, ws);
  const LossParts parts = head_losses(params, opt, grads != nullptr, ws);
  if (grads == nullptr) return parts;
  backward(params, chunk, opt, grads, ws);
  return parts;
}

// Which images to encode: every real observation and each sequence's goal image, once each.
void WorldModel::encode_chunk(const float* params, const std::uint8_t* pixels, const LossChunk& c,
                              LossWorkspace& ws) const {
  const std::int64_t n = c.n, h = c.h, hs = c.batch.steps;
  std::vector<const std::uint8_t*> rows;
  ws.obs_col.assign(n * (h + 1), -1);
  ws.goal_col.assign(n, -1);
  for (std::int64_t b = 0; b < n; ++b) {
    for (std::int64_t j = 0; j <= h; ++j) {
      const bool real = j == 0 || c.batch.weight[(c.begin + b) * hs + j - 1] > 0;
      if (!real) continue;
      ws.obs_col[b * (h + 1) + j] = static_cast<std::int64_t>(rows.size());
      rows.push_back(pixels + std::int64_t{c.batch.obs[(c.begin + b) * (hs + 1) + j]} * kPixels);
    }
    ws.goal_col[b] = static_cast<std::int64_t>(rows.size());
    rows.push_back(pixels + std::int64_t{c.batch.goal_image[c.begin + b]} * kPixels);
  }
  encode(params, rows.data(), static_cast<std::int64_t>(rows.size()), nullptr, ws.enc);
}

// T: h steps of the rollout kernel from E(o_t), recording what GruCell::backward needs.
void WorldModel::transition_forward(const float* params, const LossChunk& c,
                                    LossWorkspace& ws) const {
  const std::int64_t n = c.n, h = c.h, hs = c.batch.steps, lat = shape_.latent;
  const nn::Matrix& z = ws.enc.z;
  const GruKernel kernel = make_gru_kernel(gru_, params);
  if (static_cast<std::int64_t>(ws.steps.size()) < h) ws.steps.resize(h);
  std::vector<std::int32_t> acts(n);
  for (std::int64_t j = 0; j < h; ++j) {
    nn::GruStep& s = ws.steps[j];
    if (j == 0) {
      s.h_prev.resize(lat, n);
      for (std::int64_t b = 0; b < n; ++b) s.h_prev.col(b) = z.col(ws.obs_col[b * (h + 1)]);
    } else {
      s.h_prev = ws.steps[j - 1].h;
    }
    s.x.setZero(shape_.num_actions, n);
    for (std::int64_t b = 0; b < n; ++b) {
      acts[b] = c.batch.actions[(c.begin + b) * hs + j];
      s.x(acts[b], b) = 1.0f;
    }
    s.r.resize(lat, n);
    s.u.resize(lat, n);
    s.c.resize(lat, n);
    s.rh.resize(lat, n);
    s.h.resize(lat, n);
    const StepRecord record{s.r.data(), s.u.data(), s.c.data(), s.rh.data()};
    gru_step(kernel, s.h_prev.data(), acts.data(), n, s.h.data(), ws.rollout, &record);
  }
}

// G on every (step, sequence): column j * n + b holds [T^{j+1}; E(goal)]. Consistency pairs
// T^{j+1} with E(o_{t+j+1}) (zero and weight 0 where padded).
void WorldModel::gather_head_inputs(const LossChunk& c, float norm, const LossOptions& opt,
                                    LossWorkspace& ws) const {
  const std::int64_t n = c.n, h = c.h, hs = c.batch.steps, lat = shape_.latent;
  const nn::Matrix& z = ws.enc.z;
  const std::int64_t cols = h * n;
  ws.gin.resize(2 * lat, cols);
  ws.pred.resize(lat, cols);
  ws.cons_target.setZero(lat, cols);
  ws.targets.resize(1, cols);
  ws.weights.assign(cols, 0.0f);
  ws.cons_weights.assign(cols, 0.0f);
  for (std::int64_t j = 0; j < h; ++j)
    for (std::int64_t b = 0; b < n; ++b) {
      const std::int64_t col = j * n + b, idx = (c.begin + b) * hs + j;
      ws.gin.col(col).head(lat) = ws.steps[j].h.col(b);
      ws.gin.col(col).tail(lat) = z.col(ws.goal_col[b]);
      ws.pred.col(col) = ws.steps[j].h.col(b);
      ws.targets(0, col) = c.batch.goal[idx];
      const float w = c.batch.weight[idx] > 0 ? norm : 0.0f;
      ws.weights[col] = w;
      ws.cons_weights[col] = w * opt.lambda_c;
      const std::int64_t oc = ws.obs_col[b * (h + 1) + j + 1];
      if (oc >= 0) ws.cons_target.col(col) = z.col(oc);
    }
}

// G forward and the two losses, with their gradients (dlogits, dpred, dtarget) when wanted.
LossParts WorldModel::head_losses(const float* params, const LossOptions& opt, bool want,
                                  LossWorkspace& ws) const {
  LossParts parts;
  g1_.forward(params, ws.gin, ws.g_hidden);
  nn::activate(nn::Activation::Elu, ws.g_hidden);
  g2_.forward(params, ws.g_hidden, ws.logits);
  parts.goal_bce =
      nn::bce_with_logits(ws.logits, ws.targets, ws.weights, want ? &ws.dlogits : nullptr);
  parts.consistency =
      opt.lambda_c > 0
          ? nn::mean_squared_error(ws.pred, ws.cons_target, ws.cons_weights,
                                   want ? &ws.dpred : nullptr, want ? &ws.dtarget : nullptr)
          : 0.0;
  if (want && opt.lambda_c <= 0) {
    ws.dpred.setZero(shape_.latent, ws.pred.cols());
    ws.dtarget.setZero(shape_.latent, ws.pred.cols());
  }
  return parts;
}

// Back through G, then T (last step first), then E, accumulating into grads.
void WorldModel::backward(const float* params, const LossChunk& c, const LossOptions& opt,
                          float* grads, LossWorkspace& ws) const {
  const std::int64_t n = c.n, h = c.h, lat = shape_.latent;
  g2_.backward(params, ws.g_hidden, ws.dlogits, grads, &ws.dg_hidden);
  nn::activation_backward(nn::Activation::Elu, ws.g_hidden, ws.dg_hidden);
  g1_.backward(params, ws.gin, ws.dg_hidden, grads, &ws.dgin);

  // Gradients reaching the encoder's outputs: goal latents, consistency targets, E(o_t).
  ws.dz.setZero(lat, ws.enc.z.cols());
  for (std::int64_t j = 0; j < h; ++j)
    for (std::int64_t b = 0; b < n; ++b) {
      const std::int64_t col = j * n + b;
      ws.dz.col(ws.goal_col[b]) += ws.dgin.col(col).tail(lat);
      const std::int64_t oc = ws.obs_col[b * (h + 1) + j + 1];
      if (oc >= 0 && !opt.stop_gradient) ws.dz.col(oc) += ws.dtarget.col(col);
    }

  ws.dh.setZero(lat, n);
  for (std::int64_t j = h - 1; j >= 0; --j) {
    for (std::int64_t b = 0; b < n; ++b)
      ws.dh.col(b) += ws.dgin.col(j * n + b).head(lat) + ws.dpred.col(j * n + b);
    gru_.backward(params, ws.steps[j], ws.dh, grads, nullptr, ws.dh_prev);
    ws.dh.swap(ws.dh_prev);
  }
  for (std::int64_t b = 0; b < n; ++b) ws.dz.col(ws.obs_col[b * (h + 1)]) += ws.dh.col(b);

  encoder_backward(params, ws.enc, ws.dz, grads);
}

}  // namespace shoal::wm
