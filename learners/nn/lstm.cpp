#include "learners/nn/lstm.h"

#include "core/error.h"
#include "learners/nn/init.h"

namespace shoal::nn {
namespace {

Eigen::ArrayXXf sigmoid(const Eigen::ArrayXXf& z) { return 1.0f / (1.0f + (-z).exp()); }

}  // namespace

LstmCell::LstmCell(ParamLayout& layout, const std::string& name, std::int64_t in,
                   std::int64_t hidden)
    : in_(in),
      hidden_(hidden),
      w_(add_gate_block(layout, name, "wx", "wh", "b", 4 * hidden, in, hidden)) {}

void LstmCell::forward(const float* params, const ConstRef& x, const ConstRef& h_prev,
                       const ConstRef& c_prev, LstmStep& s) const {
  const std::int64_t h = hidden_;
  const std::int64_t batch = x.cols();
  if (x.rows() != in_ || h_prev.rows() != h || c_prev.rows() != h || h_prev.cols() != batch ||
      c_prev.cols() != batch) {
    throw InvalidArgument(
        "lstm step: x " + std::to_string(x.rows()) + " x " + std::to_string(batch) + ", h/c " +
        std::to_string(h_prev.rows()) + "/" + std::to_string(c_prev.rows()) + " rows, expected x " +
        std::to_string(in_) + " rows and h/c " + std::to_string(h) + " x " + std::to_string(batch));
  }
  s.x = x;
  s.h_prev = h_prev;
  s.c_prev = c_prev;
  // Gate pre-activations for the batch in two GEMMs, then [i, f, g, o] nonlinearities.
  s.gates.resize(4 * h, batch);
  s.gates.noalias() = view(params, w_.wx) * x;
  s.gates.noalias() += view(params, w_.wh) * h_prev;
  s.gates.colwise() += view(params, w_.b).col(0);
  s.gates.topRows(2 * h) = sigmoid(s.gates.topRows(2 * h).array()).matrix();
  s.gates.middleRows(2 * h, h) = s.gates.middleRows(2 * h, h).array().tanh().matrix();
  s.gates.bottomRows(h) = sigmoid(s.gates.bottomRows(h).array()).matrix();
  const auto i = s.gates.topRows(h).array();
  const auto f = s.gates.middleRows(h, h).array();
  const auto g = s.gates.middleRows(2 * h, h).array();
  const auto o = s.gates.bottomRows(h).array();
  s.c = (f * c_prev.array() + i * g).matrix();
  s.tanh_c = s.c.array().tanh().matrix();
  s.h = (o * s.tanh_c.array()).matrix();
}

void LstmCell::backward(const float* params, const LstmStep& s, const ConstRef& dh,
                        const ConstRef& dc, float* grads, Matrix* dx, Matrix& dh_prev,
                        Matrix& dc_prev) const {
  const std::int64_t h = hidden_;
  const std::int64_t batch = s.x.cols();
  const auto i = s.gates.topRows(h).array();
  const auto f = s.gates.middleRows(h, h).array();
  const auto g = s.gates.middleRows(2 * h, h).array();
  const auto o = s.gates.bottomRows(h).array();
  // The cell-state gradient collects dc and the path through h = o * tanh(c).
  const Eigen::ArrayXXf dct = dc.array() + dh.array() * o * (1.0f - s.tanh_c.array().square());
  Matrix dpre(4 * h, batch);
  dpre.topRows(h) = (dct * g * i * (1.0f - i)).matrix();
  dpre.middleRows(h, h) = (dct * s.c_prev.array() * f * (1.0f - f)).matrix();
  dpre.middleRows(2 * h, h) = (dct * i * (1.0f - g.square())).matrix();
  dpre.bottomRows(h) = (dh.array() * s.tanh_c.array() * o * (1.0f - o)).matrix();
  dc_prev = (dct * f).matrix();

  view(grads, w_.wx).noalias() += dpre * s.x.transpose();
  view(grads, w_.wh).noalias() += dpre * s.h_prev.transpose();
  view(grads, w_.b).col(0) += dpre.rowwise().sum();
  dh_prev.resize(h, batch);
  dh_prev.noalias() = view(params, w_.wh).transpose() * dpre;
  if (dx != nullptr) {
    dx->resize(in_, batch);
    dx->noalias() = view(params, w_.wx).transpose() * dpre;
  }
}

void LstmCell::init(std::span<float> params, std::uint64_t seed) const {
  init_glorot_uniform(params, w_.wx, in_, 4 * hidden_, seed, w_.wx_index);
  init_glorot_uniform(params, w_.wh, hidden_, 4 * hidden_, seed, w_.wh_index);
  init_zeros(params, w_.b);
  view(params.data(), w_.b).middleRows(hidden_, hidden_).setOnes();
}

}  // namespace shoal::nn
