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
constexpr std::int64_t kEncodeBlock = 4;   // images per im2col block (see encode)
constexpr std::int64_t kPanel = 4;         // columns of Eigen's GEMM panels (see encode)

std::int64_t round_up(std::int64_t n, std::int64_t m) { return (n + m - 1) / m * m; }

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
WorldModel::WorldModel(const ModelShape& s, ConvKernels kernels)
    : shape_(s),
      c1_(layout_, "enc.conv1", {kSide, kSide, 1}, s.channels, kKernel, kStride),
      c2_(layout_, "enc.conv2", after_conv({kSide, kSide, 1}, s.channels), s.channels, kKernel,
          kStride),
      c3_(layout_, "enc.conv3", after_conv(after_conv({kSide, kSide, 1}, s.channels), s.channels),
          s.channels, kKernel, kStride),
      // conv1's input is the image: it needs no input gradient.
      direct_{kernels == ConvKernels::Auto && nn::direct_conv_fits(c1_, false),
              kernels == ConvKernels::Auto && nn::direct_conv_fits(c2_, true),
              kernels == ConvKernels::Auto && nn::direct_conv_fits(c3_, true)},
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

const nn::Conv2d& WorldModel::conv(int k) const { return k == 0 ? c1_ : k == 1 ? c2_ : c3_; }

void WorldModel::conv_elu_forward(int k, const float* params, const nn::ConstRef& x, nn::Matrix& y,
                                  EncoderCache& c) const {
  if (direct_[k])
    nn::conv_forward_direct(conv(k), params, x, y, c.s[k]);
  else
    conv(k).forward(params, x, y, c.cols);
  nn::activate(nn::Activation::Elu, y);
}

void WorldModel::conv_backward(int k, const float* params, const nn::ConstRef& x,
                               const nn::ConstRef& dy, float* grads, nn::Matrix* dx,
                               EncoderCache& c) const {
  if (direct_[k]) {
    nn::conv_backward_direct(conv(k), params, x, dy, grads, dx, c.s[k]);
    return;
  }
  conv(k).im2col(x, c.cols);
  conv(k).backward(params, c.cols, dy, grads, dx, c.dcols);
}

std::int64_t WorldModel::encode_group() const {
  return direct_[0] && direct_[1] && direct_[2] ? 1 : kEncodeBlock;
}

// Each group of images goes through all three layers before the next, and only the layer outputs
// are kept for backward. The three layers have the same channel count, so they take one path:
// - The direct kernels (the default 32 channels) sum each output in one fixed order, image by
//   image, whatever else is in the batch. A group is one image: its activations stay in L1/L2
//   between the layers, and ELU runs on that image alone, so which of its floats fall in Eigen's
//   scalar tail (another exp, other rounding) does not depend on its neighbours. No blank images
//   are encoded.
// - im2col + GEMM (channel counts the direct kernels do not take, e.g. the tests' 4) goes by
//   blocks of kEncodeBlock images: a block's im2col matrices (conv2's is 157 kB per image at 32
//   channels) stay in L2, and backward rebuilds them instead of reading stored ones back from
//   memory (two or four images per block measured fastest, docs/world_model.md). Four, because
//   then every GEMM's column count (196, 784 or 64 per block) is a multiple of Eigen's 4-column
//   panels: a panel's tail columns take another code path with other rounding. A last partial
//   block is padded with blank images.
// fc is one GEMM over all images, its columns padded to whole panels (with zeros, or the blank
// images' outputs) for the same reason. An image's latent is then the same bits wherever it sits
// in a batch of any size, so plans and losses do not depend on how images are batched.
void WorldModel::encode(const float* params, const std::uint8_t* const* images, std::int64_t n,
                        float* out, EncoderCache& c) const {
  const std::int64_t group = encode_group(), convs = round_up(n, group);
  const std::int64_t cols = round_up(n, std::max(group, kPanel));
  c.x.resize(kPixels, cols);
  for (std::int64_t b = 0; b < n; ++b)
    for (std::int64_t p = 0; p < kPixels; ++p)
      c.x(p, b) = static_cast<float>(images[b][p]) * (1.0f / 255.0f);
  c.x.rightCols(cols - n).setZero();
  c.a1.resize(c1_.out_shape().size(), cols);
  c.a2.resize(c2_.out_shape().size(), cols);
  c.a3.resize(c3_.out_shape().size(), cols);
  for (std::int64_t b0 = 0; b0 < convs; b0 += group) {
    conv_elu_forward(0, params, c.x.middleCols(b0, group), c.y1, c);
    conv_elu_forward(1, params, c.y1, c.y2, c);
    conv_elu_forward(2, params, c.y2, c.y3, c);
    c.a1.middleCols(b0, group) = c.y1;
    c.a2.middleCols(b0, group) = c.y2;
    c.a3.middleCols(b0, group) = c.y3;
  }
  c.a3.rightCols(cols - convs).setZero();
  c.n = n;
  fc_.forward(params, c.a3, c.z);
  c.z.conservativeResize(Eigen::NoChange, n);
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
  const std::int64_t n = c.n;
  fc_.backward(params, c.a3.leftCols(n), dz, grads, &c.d3);
  nn::activation_backward(nn::Activation::Elu, c.a3.leftCols(n), c.d3);
  const auto layers = [&](std::int64_t b0, std::int64_t m) {
    conv_backward(2, params, c.a2.middleCols(b0, m), c.d3.middleCols(b0, m), grads, &c.d2, c);
    nn::activation_backward(nn::Activation::Elu, c.a2.middleCols(b0, m), c.d2);
    conv_backward(1, params, c.a1.middleCols(b0, m), c.d2, grads, &c.d1, c);
    nn::activation_backward(nn::Activation::Elu, c.a1.middleCols(b0, m), c.d1);
    conv_backward(0, params, c.x.middleCols(b0, m), c.d1, grads, nullptr, c);
  };
  // The direct kernels take the whole batch per layer: they add the weight gradient image by
  // image in batch order however the batch is split, and one call compares their transposed
  // weight with the current one (100 kB at 32 channels) once, not once per image.
  if (encode_group() == 1) {
    if (n > 0) layers(0, n);
    return;
  }
  // im2col blocks as in encode, the weight gradients added up over the blocks in order. The blank
  // images of the padding get a zero gradient, so they add nothing.
  const std::int64_t padded = round_up(n, kEncodeBlock);
  c.d3.conservativeResize(Eigen::NoChange, padded);
  c.d3.rightCols(padded - n).setZero();
  for (std::int64_t b0 = 0; b0 < padded; b0 += kEncodeBlock) layers(b0, kEncodeBlock);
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
  if (n <= 0 || h == 0) {
    ws.enc.n = 0;  // nothing encoded
    return {};
  }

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
