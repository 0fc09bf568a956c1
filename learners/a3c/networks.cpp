#include "learners/a3c/networks.h"

#include "core/error.h"
#include "envs/monster_kong/codes.h"
#include "learners/nn/activations.h"
#include "learners/nn/losses.h"

namespace shoal::a3c {

using nn::Activation;
using nn::Matrix;

EncoderNet::EncoderNet(nn::ParamLayout& layout, const std::string& name, Encoder kind,
                       std::int64_t input_size, nn::ImageShape image, std::int64_t mlp_hidden)
    : kind_(kind), input_size_(input_size) {
  if (kind == Encoder::Conv) {
    if (image.size() != input_size)
      throw InvalidArgument("EncoderNet: image " + std::to_string(image.height) + "x" +
                            std::to_string(image.width) + "x" + std::to_string(image.channels) +
                            " does not match the input size " + std::to_string(input_size));
    nn::ImageShape in = image;
    for (int k = 0; k < 4; ++k) {
      convs_.emplace_back(layout, name + ".conv" + std::to_string(k + 1), in, 32, 3, 2);
      in = convs_.back().out_shape();
    }
    feature_size_ = in.size();
  } else {
    dense_.emplace_back(layout, name + ".dense1", input_size, mlp_hidden);
    feature_size_ = mlp_hidden;
  }
}

void EncoderNet::pack_weights(const float* params) const {
  if (kind_ == Encoder::Mlp) packed_.pack(nn::view(params, dense_[0].weight()));
}

void EncoderNet::forward(const float* params, const nn::ConstRef& x, EncoderCache& cache,
                         bool packed) const {
  if (kind_ == Encoder::Conv) {
    cache.out.resize(convs_.size());
    scratch_.resize(convs_.size());
    for (std::size_t k = 0; k < convs_.size(); ++k) {
      if (k == 0)
        nn::conv_forward_direct(convs_[k], params, x, cache.out[k], scratch_[k]);
      else
        nn::conv_forward_direct(convs_[k], params, cache.out[k - 1], cache.out[k], scratch_[k]);
      nn::activate(Activation::Elu, cache.out[k]);
    }
  } else {
    cache.out.resize(1);
    if (packed) {
      if (packed_.rows() != dense_[0].out() || packed_.depth() != dense_[0].in())
        throw InvalidArgument(
            "EncoderNet::forward: packed weights requested but pack_weights "
            "was not called for this encoder");
      packed_.multiply(x, cache.out[0]);
      cache.out[0].colwise() += nn::view(params, dense_[0].bias()).col(0);
    } else {
      dense_[0].forward(params, x, cache.out[0]);
    }
    nn::activate(Activation::Elu, cache.out[0]);
  }
}

void EncoderNet::backward(const float* params, const nn::ConstRef& x, EncoderCache& cache,
                          Matrix& dfeat, float* grads) const {
  if (kind_ == Encoder::Conv) {
    // Input-gradient buffers per layer, so repeated calls of one size never reallocate.
    dxs_.resize(convs_.size());
    scratch_.resize(convs_.size());
    Matrix* dy = &dfeat;
    for (std::size_t k = convs_.size(); k-- > 0;) {
      nn::activation_backward(Activation::Elu, cache.out[k], *dy);
      Matrix* dx = k > 0 ? &dxs_[k] : nullptr;
      if (k == 0)
        nn::conv_backward_direct(convs_[k], params, x, *dy, grads, dx, scratch_[k]);
      else
        nn::conv_backward_direct(convs_[k], params, cache.out[k - 1], *dy, grads, dx, scratch_[k]);
      dy = dx;
    }
  } else {
    nn::activation_backward(Activation::Elu, cache.out[0], dfeat);
    dense_[0].backward(params, x, dfeat, grads, nullptr);
  }
}

void EncoderNet::init(std::span<float> params, std::uint64_t seed) const {
  for (const auto& c : convs_) c.init_glorot(params, seed);
  for (const auto& d : dense_) d.init_glorot(params, seed);
}

double EncoderNet::forward_macs() const {
  double macs = 0;
  for (const auto& c : convs_) {
    const auto o = c.out_shape();
    macs += static_cast<double>(o.height * o.width) * o.channels * 9 * c.in_shape().channels;
  }
  for (const auto& d : dense_) macs += static_cast<double>(d.in()) * d.out();
  return macs;
}

PolicyNet::PolicyNet(nn::ParamLayout& layout, const A3cConfig& cfg, std::int64_t input_size,
                     nn::ImageShape image, std::int64_t num_actions)
    : num_actions_(num_actions),
      hidden_(cfg.hidden),
      encoder_(layout, "policy.enc", cfg.encoder, input_size, image, cfg.mlp_hidden),
      core_(cfg.lstm ? std::nullopt
                     : std::optional<nn::Linear>(std::in_place, layout, "policy.core",
                                                 encoder_.feature_size(), cfg.hidden)),
      lstm_(cfg.lstm ? std::optional<nn::LstmCell>(std::in_place, layout, "policy.lstm",
                                                   encoder_.feature_size(), cfg.hidden)
                     : std::nullopt),
      value_(layout, "policy.value", cfg.hidden, 1),
      logits_(layout, "policy.logits", cfg.hidden, num_actions) {}

void PolicyNet::forward(const float* params, const nn::ConstRef& x, PolicyCache& c,
                        const Matrix* h_prev, const Matrix* c_prev, bool packed) const {
  encoder_.forward(params, x, c.enc, packed);
  if (lstm_) {
    if (!h_prev || !c_prev)
      throw InvalidArgument("PolicyNet::forward: the LSTM core needs the previous h and c");
    lstm_->forward(params, c.enc.out.back(), *h_prev, *c_prev, c.lstm);
    c.hidden = c.lstm.h;
  } else {
    core_->forward(params, c.enc.out.back(), c.hidden);
    nn::activate(Activation::Elu, c.hidden);
  }
  value_.forward(params, c.hidden, c.value);
  logits_.forward(params, c.hidden, c.logits);
  nn::log_softmax(c.logits, c.log_probs);
}

void PolicyNet::backward(const float* params, const nn::ConstRef& x, PolicyCache& c,
                         Matrix& dlogits, Matrix& dvalue, float* grads, Matrix* dh_carry,
                         Matrix* dc_carry) const {
  value_.backward(params, c.hidden, dvalue, grads, &dhidden_);
  logits_.backward(params, c.hidden, dlogits, grads, &dhidden2_);
  dhidden_ += dhidden2_;
  if (lstm_) {
    if (!dh_carry || !dc_carry)
      throw InvalidArgument("PolicyNet::backward: the LSTM core needs the carried dh and dc");
    dhidden_ += *dh_carry;
    lstm_->backward(params, c.lstm, dhidden_, *dc_carry, grads, &dfeat_, dh_prev_, dc_prev_);
    std::swap(*dh_carry, dh_prev_);
    std::swap(*dc_carry, dc_prev_);
  } else {
    nn::activation_backward(Activation::Elu, c.hidden, dhidden_);
    core_->backward(params, c.enc.out.back(), dhidden_, grads, &dfeat_);
  }
  encoder_.backward(params, x, c.enc, dfeat_, grads);
}

void PolicyNet::init(std::span<float> params, std::uint64_t seed) const {
  encoder_.init(params, seed);
  if (core_) core_->init_glorot(params, seed);
  if (lstm_) lstm_->init(params, seed);
  value_.init_normc(params, 1.0f, seed);
  logits_.init_normc(params, 0.01f, seed);
}

double PolicyNet::forward_macs() const {
  const double in = static_cast<double>(encoder_.feature_size());
  const double core = lstm_ ? 4.0 * hidden_ * (in + hidden_) : hidden_ * in;
  return encoder_.forward_macs() + core + static_cast<double>(hidden_) * (1 + num_actions_);
}

void gather_caches(std::span<const PolicyCache> steps, PolicyCache& all) {
  if (steps.empty()) throw InvalidArgument("gather_caches: no steps");
  const std::int64_t t_count = static_cast<std::int64_t>(steps.size());
  // Column block t of dst is step t's matrix; every step's must have the first one's shape.
  const auto concat = [&](const char* what, auto get, Matrix& dst) {
    const Matrix& first = get(steps[0]);
    const std::int64_t rows = first.rows(), cols = first.cols();
    dst.resize(rows, cols * t_count);
    for (std::int64_t t = 0; t < t_count; ++t) {
      const Matrix& m = get(steps[static_cast<std::size_t>(t)]);
      if (m.rows() != rows || m.cols() != cols)
        throw InvalidArgument(std::string("gather_caches: step ") + std::to_string(t) + "'s " +
                              what + " is " + std::to_string(m.rows()) + " x " +
                              std::to_string(m.cols()) + ", step 0's " + std::to_string(rows) +
                              " x " + std::to_string(cols));
      dst.middleCols(t * cols, cols) = m;
    }
  };
  const PolicyCache& s0 = steps[0];
  if (s0.lstm.h.size() != 0)
    throw InvalidArgument(
        "gather_caches: an LSTM step depends on the previous one; gather only "
        "feed-forward steps");
  all.enc.out.resize(s0.enc.out.size());
  for (std::size_t k = 0; k < s0.enc.out.size(); ++k)
    concat(
        "encoder output", [k](const PolicyCache& c) -> const Matrix& { return c.enc.out.at(k); },
        all.enc.out[k]);
  concat(
      "hidden", [](const PolicyCache& c) -> const Matrix& { return c.hidden; }, all.hidden);
}

IcmNet::IcmNet(nn::ParamLayout& layout, const A3cConfig& cfg, std::int64_t input_size,
               nn::ImageShape image, std::int64_t num_actions)
    : num_actions_(num_actions),
      eta_(cfg.eta),
      beta_(cfg.beta),
      weight_(cfg.predictor_weight),
      encoder_(layout, "icm.enc", cfg.encoder, input_size, image, cfg.mlp_hidden),
      inv1_(layout, "icm.inv1", 2 * encoder_.feature_size(), cfg.icm_hidden),
      inv2_(layout, "icm.inv2", cfg.icm_hidden, num_actions),
      fwd1_(layout, "icm.fwd1", encoder_.feature_size() + num_actions, cfg.icm_hidden),
      fwd2_(layout, "icm.fwd2", cfg.icm_hidden, encoder_.feature_size()) {}

void IcmNet::init(std::span<float> params, std::uint64_t seed) const {
  encoder_.init(params, seed);
  inv1_.init_glorot(params, seed);
  inv2_.init_glorot(params, seed);
  fwd1_.init_glorot(params, seed);
  fwd2_.init_glorot(params, seed);
}

double IcmNet::head_macs() const {
  return static_cast<double>(inv1_.in()) * inv1_.out() +
         static_cast<double>(inv2_.in()) * inv2_.out() +
         static_cast<double>(fwd1_.in()) * fwd1_.out() +
         static_cast<double>(fwd2_.in()) * fwd2_.out();
}

IcmOutput IcmNet::run(const float* params, const nn::ConstRef& obs,
                      std::span<const std::int64_t> first, std::span<const std::int64_t> second,
                      std::span<const std::int32_t> actions, float* grads) {
  const auto n = static_cast<std::int64_t>(first.size());
  if (static_cast<std::int64_t>(second.size()) != n ||
      static_cast<std::int64_t>(actions.size()) != n)
    throw InvalidArgument("IcmNet::run: " + std::to_string(first.size()) + " first, " +
                          std::to_string(second.size()) + " second and " +
                          std::to_string(actions.size()) + " actions; they must be equal");
  const std::int64_t f = encoder_.feature_size();
  const std::int64_t a_count = num_actions_;
  encoder_.forward(params, obs, enc_);
  const Matrix& phi = enc_.out.back();

  // Gather the two models' inputs: [phi1; phi2] and [phi1; onehot(a)].
  in_inv_.resize(2 * f, n);
  in_fwd_.resize(f + a_count, n);
  for (std::int64_t k = 0; k < n; ++k) {
    if (actions[k] < 0 || actions[k] >= a_count)
      throw InvalidArgument("IcmNet::run: action " + std::to_string(actions[k]) + " outside [0, " +
                            std::to_string(a_count) + ")");
    in_inv_.col(k).head(f) = phi.col(first[k]);
    in_inv_.col(k).tail(f) = phi.col(second[k]);
    in_fwd_.col(k).head(f) = phi.col(first[k]);
    in_fwd_.col(k).tail(a_count).setZero();
    in_fwd_(f + actions[k], k) = 1.0f;
  }

  // Inverse model: cross-entropy of the action that was taken.
  inv1_.forward(params, in_inv_, h_inv_);
  nn::activate(Activation::Relu, h_inv_);
  inv2_.forward(params, h_inv_, logits_inv_);
  IcmOutput out;
  out.inverse_loss =
      nn::cross_entropy_with_logits(logits_inv_, actions, {}, grads ? &dlogits_ : nullptr);

  // Forward model: error of the predicted next features, which is also the curiosity reward.
  fwd1_.forward(params, in_fwd_, h_fwd_);
  nn::activate(Activation::Relu, h_fwd_);
  fwd2_.forward(params, h_fwd_, pred_);
  out.intrinsic.resize(static_cast<std::size_t>(n));
  dpred_.resize(f, n);
  double sum = 0;
  for (std::int64_t k = 0; k < n; ++k) {
    dpred_.col(k) = pred_.col(k) - phi.col(second[k]);
    const double e = 0.5 * static_cast<double>(dpred_.col(k).squaredNorm());
    sum += e;
    out.intrinsic[k] = static_cast<float>(eta_ * e);
  }
  out.forward_loss = n > 0 ? sum / n : 0.0;
  if (!grads || n == 0) return out;

  // Backward of weight * ((1 - beta) L_inv + beta L_fwd); phi2 receives the forward model's
  // gradient too (the reference does not stop it).
  dfeat_.setZero(f, phi.cols());
  dpred_ *= static_cast<float>(weight_ * beta_ / n);
  fwd2_.backward(params, h_fwd_, dpred_, grads, &dh_);
  nn::activation_backward(Activation::Relu, h_fwd_, dh_);
  fwd1_.backward(params, in_fwd_, dh_, grads, &dx_);
  for (std::int64_t k = 0; k < n; ++k) {
    dfeat_.col(first[k]) += dx_.col(k).head(f);
    dfeat_.col(second[k]) -= dpred_.col(k);
  }
  dlogits_ *= static_cast<float>(weight_ * (1.0 - beta_));
  inv2_.backward(params, h_inv_, dlogits_, grads, &dh_);
  nn::activation_backward(Activation::Relu, h_inv_, dh_);
  inv1_.backward(params, in_inv_, dh_, grads, &dx_);
  for (std::int64_t k = 0; k < n; ++k) {
    dfeat_.col(first[k]) += dx_.col(k).head(f);
    dfeat_.col(second[k]) += dx_.col(k).tail(f);
  }
  encoder_.backward(params, obs, enc_, dfeat_, grads);
  return out;
}

void grid_features(const std::uint8_t* row, std::int64_t rows, std::int64_t cols, float* out) {
  const std::int64_t cells = rows * cols;
  std::fill(out, out + 6 * cells, 0.0f);
  for (std::int64_t c = 0; c < cells; ++c) {
    const std::uint8_t code = row[c];
    if (kong_is_wall_code(code)) out[c] = 1;
    if (code == kKongLadder) out[cells + c] = 1;
    if (code == kKongFire) out[2 * cells + c] = 1;
    if (code == kKongMonster) out[3 * cells + c] = 1;
    if (code == kKongPrincess) out[4 * cells + c] = 1;
  }
  const std::int64_t r = std::min<std::int64_t>(row[cells], rows - 1);
  const std::int64_t c = std::min<std::int64_t>(row[cells + 1], cols - 1);
  out[5 * cells + r * cols + c] = 1;
}

namespace {

// The symbolic tail's player state as 5 scalars: x and y offsets / 30, speed / 8, jumping,
// on-ladder.
void symbolic_scalars(const std::uint8_t* tail, float* s) {
  constexpr float kHalfPx = 1.0f / (2 * 15);
  s[0] = tail[2] * kHalfPx;
  s[1] = tail[3] * kHalfPx;
  s[2] = (static_cast<float>(tail[4]) - 128.0f) / 128.0f;
  s[3] = tail[5];
  s[4] = tail[6];
}

}  // namespace

void symbolic_features(const std::uint8_t* row, std::int64_t rows, std::int64_t cols, float* out) {
  // The tail's first two bytes are the player's cell, where grid_features reads it.
  grid_features(row, rows, cols, out);
  symbolic_scalars(row + rows * cols, out + grid_feature_size(rows, cols));
}

void egocentric_features(const std::uint8_t* row, std::int64_t rows, std::int64_t cols,
                         float* out) {
  const std::int64_t wr = 2 * kKongEgoHalfRows + 1, wc = 2 * cols - 1, plane = wr * wc;
  std::fill(out, out + egocentric_feature_size(rows, cols), 0.0f);
  const std::uint8_t* tail = row + rows * cols;
  const std::int64_t pr = std::min<std::int64_t>(tail[0], rows - 1);
  const std::int64_t pc = std::min<std::int64_t>(tail[1], cols - 1);
  std::int64_t princess = -1;
  for (std::int64_t v = 0; v < wr; ++v)
    for (std::int64_t u = 0; u < wc; ++u) {
      const std::int64_t r = pr + v - kKongEgoHalfRows, c = pc + u - (cols - 1);
      const std::int64_t at = v * wc + u;
      if (r < 0 || c < 0 || r >= rows || c >= cols) {
        out[at] = 1;  // off the map: wall
        continue;
      }
      const std::uint8_t code = row[r * cols + c];
      if (kong_is_wall_code(code)) out[at] = 1;
      if (code == kKongLadder) out[plane + at] = 1;
      if (code == kKongFire) out[2 * plane + at] = 1;
      if (code == kKongMonster) out[3 * plane + at] = 1;
      if (code == kKongPrincess) out[4 * plane + at] = 1;
    }
  for (std::int64_t c = 0; c < rows * cols && princess < 0; ++c)
    if (row[c] == kKongPrincess) princess = c;
  float* s = out + 5 * plane;
  symbolic_scalars(tail, s);
  if (princess >= 0) {
    s[5] = static_cast<float>(princess / cols - pr) / static_cast<float>(rows);
    s[6] = static_cast<float>(princess % cols - pc) / static_cast<float>(cols);
  }
}

void pixels_to_hwc(const std::uint8_t* chw, nn::ImageShape s, float* hwc) {
  const std::int64_t plane = s.height * s.width;
  constexpr float kScale = 1.0f / 255.0f;
  for (std::int64_t c = 0; c < s.channels; ++c) {
    const std::uint8_t* src = chw + c * plane;
    for (std::int64_t p = 0; p < plane; ++p) hwc[p * s.channels + c] = src[p] * kScale;
  }
}

}  // namespace shoal::a3c
