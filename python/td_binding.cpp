// The nexting learner in Python: a batch of multi-timescale TD(lambda) agents (TdAgentBatch),
// driven with numpy arrays. Inputs are checked here for shape and dtype; the learner checks the
// feature indices (and changes nothing when they are bad). The GIL is released while updating.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "learners/nexting/td_agent_batch.h"

namespace py = pybind11;

namespace shoal {
namespace {

using I32 = py::array_t<int32_t, py::array::c_style | py::array::forcecast>;
using F32 = py::array_t<float, py::array::c_style | py::array::forcecast>;
using U8 = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;

void expect_shape(const char* name, const py::array& a, std::vector<py::ssize_t> want) {
  bool ok = a.ndim() == static_cast<py::ssize_t>(want.size());
  for (std::size_t d = 0; ok && d < want.size(); ++d) ok = a.shape(d) == want[d];
  if (ok) return;
  std::string got = "(", exp = "(";
  for (py::ssize_t d = 0; d < a.ndim(); ++d) got += std::to_string(a.shape(d)) + ",";
  for (auto d : want) exp += std::to_string(d) + ",";
  throw py::value_error(std::string(name) + " must have shape " + exp + "), got " + got + ")");
}

class PyTdAgents {
 public:
  PyTdAgents(int64_t num_agents, int64_t num_features, std::vector<float> gammas, float lambda,
             float alpha, const std::string& trace, int32_t num_active, int threads)
      : parallel_{threads, 0} {
    TdConfig c;
    c.gammas = std::move(gammas);
    c.lambda = lambda;
    c.alpha = alpha;
    c.num_features = num_features;
    c.num_active = num_active;
    if (trace == "accumulating")
      c.trace = TraceKind::Accumulating;
    else if (trace == "replacing")
      c.trace = TraceKind::Replacing;
    else
      throw py::value_error("trace '" + trace + "', expected accumulating or replacing");
    batch_ = std::make_unique<TdAgentBatch>(c, num_agents);
  }

  // All weights as an (A, P, n) float32 view; writable so that initial values can be set.
  py::array weights(const py::object& self) {
    const auto a = batch_->num_agents(), p = batch_->num_predictions(), n = batch_->num_features();
    return py::array(py::dtype::of<float>(), {a, p, n}, {}, batch_->weights(0).data(), self);
  }

  // Predictions (A, P) for active features (A, m).
  py::array_t<float> predict(const I32& active) {
    const auto a = batch_->num_agents(), p = batch_->num_predictions();
    expect_shape("active", active, {a, batch_->config().num_active});
    check_indices(active);
    py::array_t<float> out({a, p});
    for (int64_t i = 0; i < a; ++i)
      for (int64_t k = 0; k < p; ++k)
        out.mutable_at(i, k) = batch_->predict(i, k, active.data(i, 0));
    return out;
  }

  // One transition per agent; kind per agent: 0 continue, 1 terminal, 2 truncated, 3 skip.
  void update(const I32& active, const F32& cumulant, const I32& next_active, const U8& kind) {
    const int64_t a = batch_->num_agents(), m = batch_->config().num_active;
    expect_shape("active", active, {a, m});
    expect_shape("next_active", next_active, {a, m});
    if (cumulant.ndim() == 1)
      expect_shape("cumulant", cumulant, {a});
    else
      expect_shape("cumulant", cumulant, {a, batch_->num_predictions()});
    expect_shape("kind", kind, {a});
    for (int64_t i = 0; i < a; ++i)
      if (kind.data()[i] > 3)
        throw py::value_error("kind " + std::to_string(kind.data()[i]) + " of agent " +
                              std::to_string(i) + " is out of range [0, 3]");
    py::gil_scoped_release release;
    batch_->update(
        {active.data(), static_cast<std::size_t>(active.size())},
        {cumulant.data(), static_cast<std::size_t>(cumulant.size())},
        {next_active.data(), static_cast<std::size_t>(next_active.size())},
        {reinterpret_cast<const TdTransition*>(kind.data()), static_cast<std::size_t>(kind.size())},
        parallel_);
  }

  void clear_traces() { batch_->clear_traces(); }
  int64_t num_agents() const { return batch_->num_agents(); }
  int64_t num_predictions() const { return batch_->num_predictions(); }

 private:
  void check_indices(const I32& active) const {
    const auto n = batch_->num_features();
    for (py::ssize_t k = 0; k < active.size(); ++k)
      if (active.data()[k] < 0 || active.data()[k] >= n)
        throw py::value_error("feature index " + std::to_string(active.data()[k]) +
                              " is out of range [0, " + std::to_string(n - 1) + "]");
  }

  std::unique_ptr<TdAgentBatch> batch_;
  ParallelConfig parallel_;
};

}  // namespace

void bind_td(py::module_& m) {
  // The docstrings are what help() and editors show (python/shoal/_shoal.pyi repeats them).
  py::class_<PyTdAgents>(m, "TdAgents",
                         "A batch of nexting learners: num_agents linear TD(lambda) agents, each "
                         "with one prediction per discount in gammas over num_features binary "
                         "features (docs/nexting.md)")
      .def(py::init<int64_t, int64_t, std::vector<float>, float, float, const std::string&, int32_t,
                    int>(),
           py::arg("num_agents"), py::arg("num_features"),
           py::arg("gammas") = std::vector<float>{0.0f, 0.2f, 0.5f, 0.8f, 0.9f, 0.975f},
           py::arg("lam") = 0.9f, py::arg("alpha") = 0.1f, py::arg("trace") = "accumulating",
           py::arg("num_active") = 1, py::arg("num_threads") = 1,
           "trace is 'accumulating' or 'replacing'; num_active features are on per step")
      .def_property_readonly("num_agents", &PyTdAgents::num_agents)
      .def_property_readonly("num_predictions", &PyTdAgents::num_predictions)
      .def(
          "weights", [](py::object self) { return self.cast<PyTdAgents&>().weights(self); },
          "All weights as a writable (num_agents, num_predictions, num_features) float32 view")
      .def("predict", &PyTdAgents::predict, py::arg("active"),
           "Predictions (num_agents, num_predictions) for int32 active-feature indices "
           "(num_agents, num_active)")
      .def("update", &PyTdAgents::update, py::arg("active"), py::arg("cumulant"),
           py::arg("next_active"), py::arg("kind"),
           "One transition per agent: active and next_active int32 (num_agents, num_active), "
           "cumulant float32 (num_agents,) or (num_agents, num_predictions), kind uint8 "
           "(num_agents,): 0 continue, 1 terminal, 2 truncated, 3 skip")
      .def("clear_traces", &PyTdAgents::clear_traces, "Zero every eligibility trace");
}

}  // namespace shoal
