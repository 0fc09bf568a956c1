// The world-model planner in Python: load a checkpoint written by `shoal worldmodel train` (or
// by `train_world_model` below), encode observations and plan for a batch of games with the
// depth-d BFS planner. Inputs are checked here (dtype, shape); the GIL is released while working.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <string>

#include "learners/world_model/planner.h"
#include "learners/world_model/trainer.h"

namespace py = pybind11;

namespace shoal {
namespace {

using U8 = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;

// Rows of a (B, 28, 28) uint8 batch; ValueError naming the argument otherwise.
std::vector<const uint8_t*> image_rows(const char* name, const py::array& images, int64_t batch) {
  if (images.dtype().kind() != 'u' || images.itemsize() != 1)
    throw py::type_error(std::string(name) + " must be a uint8 array, got dtype " +
                         std::string(py::str(images.dtype())));
  if (images.ndim() != 3 || images.shape(1) != 28 || images.shape(2) != 28 ||
      (batch >= 0 && images.shape(0) != batch)) {
    std::string got = "(";
    for (py::ssize_t d = 0; d < images.ndim(); ++d) got += std::to_string(images.shape(d)) + ",";
    throw py::value_error(std::string(name) + " must have shape (" +
                          (batch >= 0 ? std::to_string(batch) : std::string("B")) +
                          ", 28, 28), got " + got + ")");
  }
  if (!(images.flags() & py::array::c_style))
    throw py::value_error(std::string(name) + " must be C-contiguous (numpy.ascontiguousarray)");
  std::vector<const uint8_t*> rows(images.shape(0));
  const auto* base = static_cast<const uint8_t*>(images.data());
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = base + i * 784;
  return rows;
}

class PyWorldModelPlanner {
 public:
  PyWorldModelPlanner(const std::string& checkpoint, int64_t depth, int threads)
      : loaded_(wm::load_world_model(checkpoint)),
        planner_(*loaded_.model, loaded_.params.data(), depth),
        parallel_{threads, 0} {}

  // (B, latent) float32 latents E(images).
  py::array_t<float> encode(const py::array& images) {
    const auto rows = image_rows("images", images, -1);
    const auto n = static_cast<int64_t>(rows.size()), lat = loaded_.model->shape().latent;
    py::array_t<float> out({n, lat});
    float* o = out.mutable_data();
    {
      py::gil_scoped_release release;
      loaded_.model->encode_parallel(loaded_.params.data(), rows.data(), n, o, parallel_);
    }
    return out;
  }

  // (actions (B, depth) int32 padded with -1, lengths (B,) int32, G values (B,) float32).
  py::tuple plan(const py::array& obs, const py::array& goals) {
    const auto rows = image_rows("observations", obs, -1);
    const auto n = static_cast<int64_t>(rows.size());
    const auto goal_rows = image_rows("goals", goals, n);
    const int64_t lat = loaded_.model->shape().latent, depth = planner_.depth();
    std::vector<float> z(lat * n), zg(lat * n);
    wm::PlanBatch p;
    {
      py::gil_scoped_release release;
      loaded_.model->encode_parallel(loaded_.params.data(), rows.data(), n, z.data(), parallel_);
      loaded_.model->encode_parallel(loaded_.params.data(), goal_rows.data(), n, zg.data(),
                                     parallel_);
      p = planner_.plan(z.data(), zg.data(), n, parallel_);
    }
    py::array_t<int32_t> actions({n, depth});
    std::copy(p.actions.begin(), p.actions.end(), actions.mutable_data());
    py::array_t<int32_t> lengths(n);
    std::copy(p.length.begin(), p.length.end(), lengths.mutable_data());
    py::array_t<float> probs(n);
    std::copy(p.prob.begin(), p.prob.end(), probs.mutable_data());
    return py::make_tuple(actions, lengths, probs);
  }

  int64_t depth() const { return planner_.depth(); }
  int64_t num_actions() const { return loaded_.model->shape().num_actions; }
  int64_t latent() const { return loaded_.model->shape().latent; }
  py::object config() const {
    return py::module_::import("json").attr("loads")(loaded_.config.to_json().dump());
  }

 private:
  wm::LoadedModel loaded_;
  wm::BfsPlanner planner_;
  ParallelConfig parallel_;
};

// Trains a world model from a JSON config (the keys of docs/world_model.md) and writes its
// checkpoint; returns {"seconds", "samples"}.
py::dict train_world_model(const std::string& config_json) {
  const auto cfg = wm::parse_config(nlohmann::json::parse(config_json));
  double seconds = 0;
  int64_t samples = 0;
  {
    py::gil_scoped_release release;
    wm::Trainer trainer(cfg);
    seconds = trainer.run();
    samples = trainer.samples();
  }
  py::dict d;
  d["seconds"] = seconds;
  d["samples"] = samples;
  return d;
}

}  // namespace

void bind_world_model(py::module_& m) {
  // The docstrings are what help() and editors show (python/shoal/_shoal.pyi repeats them).
  py::class_<PyWorldModelPlanner>(m, "WorldModelPlanner",
                                  "The world model of a checkpoint (`shoal worldmodel train` or "
                                  "train_world_model) with its depth-d BFS planner "
                                  "(docs/world_model.md)")
      .def(py::init<const std::string&, int64_t, int>(), py::arg("checkpoint"),
           py::arg("depth") = 5, py::arg("num_threads") = 1)
      .def_property_readonly("depth", &PyWorldModelPlanner::depth)
      .def_property_readonly("num_actions", &PyWorldModelPlanner::num_actions)
      .def_property_readonly("latent", &PyWorldModelPlanner::latent)
      .def_property_readonly("config", &PyWorldModelPlanner::config)
      .def("encode", &PyWorldModelPlanner::encode, py::arg("images"),
           "Latents (B, latent) float32 of uint8 images (B, 28, 28)")
      .def("plan", &PyWorldModelPlanner::plan, py::arg("observations"), py::arg("goals"),
           "For uint8 (B, 28, 28) observations and goal images: (actions (B, depth) int32 "
           "padded with -1, lengths (B,) int32, goal probabilities (B,) float32), each game's "
           "best action sequence in the depth-d tree");
  m.def("train_world_model", &train_world_model, py::arg("config_json"),
        "Train a world model (config as JSON) and write its checkpoint");
}

}  // namespace shoal
