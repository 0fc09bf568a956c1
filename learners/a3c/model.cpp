#include "learners/a3c/model.h"

#include "batch_envs/registry.h"
#include "core/error.h"
#include "envs/monster_kong/codes.h"

namespace shoal::a3c {

A3cModel::A3cModel(const A3cConfig& cfg, const EnvSpec& spec, std::int64_t rows, std::int64_t cols)
    : rows_(rows), cols_(cols), num_actions_(spec.num_actions) {
  const auto& shape = spec.observation.shape;
  if (spec.observation.dtype != DType::UInt8)
    throw ConfigError("a3c: env " + spec.id + " has a non-uint8 observation");
  row_bytes_ = 1;
  for (auto d : shape) row_bytes_ *= static_cast<std::size_t>(d);
  if (cfg.encoder == Encoder::Conv) {
    if (shape.size() != 3)
      throw ConfigError("a3c: encoder \"conv\" needs a (stack, S, S) pixel observation; env " +
                        spec.id + " gives '" + spec.observation.name +
                        "' (set the env's \"obs\": \"pixels\", or encoder \"mlp\" for grid)");
    image_ = {shape[1], shape[2], shape[0]};
    input_size_ = image_.size();
  } else if (spec.observation.name == "symbolic") {
    if (shape.size() != 1 || shape[0] != rows * cols + kKongSymbolicTail)
      throw ConfigError("a3c: encoder \"mlp\" on the symbolic observation needs rows*cols + " +
                        std::to_string(kKongSymbolicTail) + " bytes; env " + spec.id + " gives " +
                        std::to_string(shape.empty() ? 0 : shape[0]));
    input_ = cfg.egocentric ? Input::Egocentric : Input::Symbolic;
    input_size_ =
        cfg.egocentric ? egocentric_feature_size(rows, cols) : symbolic_feature_size(rows, cols);
  } else {
    if (cfg.egocentric)
      throw ConfigError(
          "a3c: config key 'view' = \"egocentric\" needs the symbolic observation "
          "(env \"obs\": \"symbolic\"); env " +
          spec.id + " gives '" + spec.observation.name + "'");
    if (shape.size() != 1 || shape[0] != rows * cols + 2)
      throw ConfigError("a3c: encoder \"mlp\" needs the grid observation (rows*cols + 2 = " +
                        std::to_string(rows * cols + 2) + " codes) or the symbolic one; env " +
                        spec.id + " gives '" + spec.observation.name +
                        "' (set the env's \"obs\": \"grid\" or \"symbolic\")");
    input_ = Input::Grid;
    input_size_ = grid_feature_size(rows, cols);
  }
  policy_ = std::make_unique<PolicyNet>(layout_, cfg, input_size_, image_, num_actions_);
  policy_size_ = layout_.size();
  if (cfg.icm) icm_ = std::make_unique<IcmNet>(layout_, cfg, input_size_, image_, num_actions_);
}

std::vector<float> A3cModel::initial_params(std::uint64_t seed) const {
  std::vector<float> p(static_cast<std::size_t>(layout_.size()), 0.0f);
  policy_->init(p, seed);
  if (icm_) icm_->init(p, seed);
  return p;
}

void A3cModel::encode(const std::byte* row, float* column) const {
  const auto* u8 = reinterpret_cast<const std::uint8_t*>(row);
  switch (input_) {
    case Input::Pixels:
      pixels_to_hwc(u8, image_, column);
      break;
    case Input::Grid:
      grid_features(u8, rows_, cols_, column);
      break;
    case Input::Symbolic:
      symbolic_features(u8, rows_, cols_, column);
      break;
    case Input::Egocentric:
      egocentric_features(u8, rows_, cols_, column);
      break;
  }
}

double A3cModel::macs_per_trained_step() const {
  // Policy: forward when acting, backward (about twice a forward) when training.
  double macs = 3 * policy_->forward_macs();
  // ICM: the encoder sees each observation once (plus the rare terminal one) and both heads one
  // transition; forward + backward.
  if (icm_) macs += 3 * (icm_->encoder_macs() + icm_->head_macs());
  return macs;
}

std::unique_ptr<A3cModel> make_model(const A3cConfig& cfg) {
  MakeOptions opt;
  opt.num_envs = 1;
  opt.config = cfg.env;
  auto env = make_env(cfg.env_id, opt);
  return std::make_unique<A3cModel>(cfg, env->spec(), env->spec().grid_rows, env->spec().grid_cols);
}

}  // namespace shoal::a3c
