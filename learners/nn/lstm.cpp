#include "learners/nn/lstm.h"

#include "kernels/error.h"
#include "learners/nn/init.h"

namespace shoal::nn {
namespace {

Eigen::ArrayXXf sigmoid(const Eigen::ArrayXXf& z) { return 1.0f / (1.0f + (-z).exp()); }

}  // namespace

LstmCell::LstmCell(ParamLayout& layout, const std::string& name, std::int64_t in,
                   std::int64_t hidden)
    : in_(in), hidden_(hidden) {
  wx_index_ = static_cast<std::uint32_t>(layout.add(name + ".wx", 4 * hidden, in));
  wh_index_ = static_cast<std::uint32_t>(layout.add(name + ".wh", 4 * hidden, hidden));
  wx_ = layout.tensor(wx_index_);
  wh_ = layout.tensor(wh_index_);
  b_ = layout.tensor(layout.add(name + ".b", 4 * hidden, 1));
}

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
  s.gates.noalias() = view(params, wx_) * x;
  s.gates.noalias() += view(params, wh_) * h_prev;
  s.gates.colwise() += view(params, b_).col(0);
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

  view(grads, wx_).noalias() += dpre * s.x.transpose();
  view(grads, wh_).noalias() += dpre * s.h_prev.transpose();
  view(grads, b_).col(0) += dpre.rowwise().sum();
  dh_prev.resize(h, batch);
  dh_prev.noalias() = view(params, wh_).transpose() * dpre;
  if (dx != nullptr) {
    dx->resize(in_, batch);
    dx->noalias() = view(params, wx_).transpose() * dpre;
  }
}

void LstmCell::init(std::span<float> params, std::uint64_t seed) const {
  init_glorot_uniform(params, wx_, in_, 4 * hidden_, seed, wx_index_);
  init_glorot_uniform(params, wh_, hidden_, 4 * hidden_, seed, wh_index_);
  init_zeros(params, b_);
  view(params.data(), b_).middleRows(hidden_, hidden_).setOnes();
}

}  // namespace shoal::nn
