#include "learners/nn/gru.h"

#include "core/error.h"
#include "learners/nn/init.h"

namespace shoal::nn {

GruCell::GruCell(ParamLayout& layout, const std::string& name, std::int64_t in, std::int64_t hidden)
    : in_(in),
      hidden_(hidden),
      gates_(add_gate_block(layout, name, "wgx", "wgh", "bg", 2 * hidden, in, hidden)),
      cand_(add_gate_block(layout, name, "wcx", "wch", "bc", hidden, in, hidden)) {}

void GruCell::forward(const float* params, const ConstRef& x, const ConstRef& h_prev,
                      GruStep& s) const {
  const std::int64_t h = hidden_;
  const std::int64_t batch = x.cols();
  if (x.rows() != in_ || h_prev.rows() != h || h_prev.cols() != batch) {
    throw InvalidArgument("gru step: x " + std::to_string(x.rows()) + " x " +
                          std::to_string(batch) + ", h " + std::to_string(h_prev.rows()) + " x " +
                          std::to_string(h_prev.cols()) + ", expected x " + std::to_string(in_) +
                          " rows and h " + std::to_string(h) + " x " + std::to_string(batch));
  }
  s.x = x;
  s.h_prev = h_prev;
  // Reset and update gates.
  Matrix gates(2 * h, batch);
  gates.noalias() = view(params, gates_.wx) * x;
  gates.noalias() += view(params, gates_.wh) * h_prev;
  gates.colwise() += view(params, gates_.b).col(0);
  gates = (1.0f / (1.0f + (-gates.array()).exp())).matrix();
  s.r = gates.topRows(h);
  s.u = gates.bottomRows(h);
  // Candidate from the reset-gated state, then the interpolation.
  s.rh = (s.r.array() * h_prev.array()).matrix();
  s.c.resize(h, batch);
  s.c.noalias() = view(params, cand_.wx) * x;
  s.c.noalias() += view(params, cand_.wh) * s.rh;
  s.c.colwise() += view(params, cand_.b).col(0);
  s.c = s.c.array().tanh().matrix();
  s.h = (s.u.array() * h_prev.array() + (1.0f - s.u.array()) * s.c.array()).matrix();
}

void GruCell::backward(const float* params, const GruStep& s, const ConstRef& dh, float* grads,
                       Matrix* dx, Matrix& dh_prev) const {
  const std::int64_t h = hidden_;
  const std::int64_t batch = s.x.cols();
  // Through the interpolation h = u * h_prev + (1 - u) * c.
  const Eigen::ArrayXXf du = dh.array() * (s.h_prev.array() - s.c.array());
  const Matrix dc_pre =
      (dh.array() * (1.0f - s.u.array()) * (1.0f - s.c.array().square())).matrix();
  dh_prev = (dh.array() * s.u.array()).matrix();

  // Through the candidate.
  view(grads, cand_.wx).noalias() += dc_pre * s.x.transpose();
  view(grads, cand_.wh).noalias() += dc_pre * s.rh.transpose();
  view(grads, cand_.b).col(0) += dc_pre.rowwise().sum();
  const Matrix drh = view(params, cand_.wh).transpose() * dc_pre;
  dh_prev.array() += drh.array() * s.r.array();

  // Through the gates.
  Matrix dg_pre(2 * h, batch);
  dg_pre.topRows(h) =
      (drh.array() * s.h_prev.array() * s.r.array() * (1.0f - s.r.array())).matrix();
  dg_pre.bottomRows(h) = (du * s.u.array() * (1.0f - s.u.array())).matrix();
  view(grads, gates_.wx).noalias() += dg_pre * s.x.transpose();
  view(grads, gates_.wh).noalias() += dg_pre * s.h_prev.transpose();
  view(grads, gates_.b).col(0) += dg_pre.rowwise().sum();
  dh_prev.noalias() += view(params, gates_.wh).transpose() * dg_pre;
  if (dx != nullptr) {
    dx->resize(in_, batch);
    dx->noalias() = view(params, cand_.wx).transpose() * dc_pre;
    dx->noalias() += view(params, gates_.wx).transpose() * dg_pre;
  }
}

void GruCell::init(std::span<float> params, std::uint64_t seed) const {
  init_glorot_uniform(params, gates_.wx, in_ + hidden_, 2 * hidden_, seed, gates_.wx_index);
  init_glorot_uniform(params, gates_.wh, in_ + hidden_, 2 * hidden_, seed, gates_.wh_index);
  init_constant(params, gates_.b, 1.0f);
  init_glorot_uniform(params, cand_.wx, in_ + hidden_, hidden_, seed, cand_.wx_index);
  init_glorot_uniform(params, cand_.wh, in_ + hidden_, hidden_, seed, cand_.wh_index);
  init_zeros(params, cand_.b);
}

}  // namespace shoal::nn
