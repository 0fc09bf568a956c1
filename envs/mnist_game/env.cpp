#include "envs/mnist_game/env.h"

#include <algorithm>
#include <filesystem>
#include <map>
#include <mutex>

#include "batch_envs/config.h"
#include "batch_envs/vector_env.h"
#include "core/error.h"

namespace shoal {
namespace {

constexpr const char* kId = "MnistGame-v0";

const nlohmann::json& defaults() {
  static const nlohmann::json d = {
      {"ops", "linear"}, {"targets", {0}}, {"obs", "pixels"}, {"data_dir", ""}, {"split", "train"}};
  return d;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t") - b + 1);
}

MnistObs parse_obs(const std::string& text) {
  if (text == "pixels") return MnistObs::Pixels;
  if (text == "index") return MnistObs::Index;
  if (text == "digit") return MnistObs::Digit;
  throw ConfigError(std::string(kId) + ": config key 'obs' = \"" + text +
                    "\", expected \"pixels\", \"index\" or \"digit\"");
}

std::vector<int32_t> parse_targets(const nlohmann::json& targets) {
  const std::string where = std::string(kId) + ": config key 'targets' = " + targets.dump();
  if (targets.empty()) throw ConfigError(where + " is empty; give at least one digit 0-9");
  std::vector<int32_t> out;
  for (const auto& t : targets) {
    if (!t.is_number_integer() || t.get<int64_t>() < 0 || t.get<int64_t>() > 9)
      throw ConfigError(where + ": " + t.dump() + " is not a digit 0-9");
    const auto d = t.get<int32_t>();
    if (std::find(out.begin(), out.end(), d) != out.end())
      throw ConfigError(where + ": digit " + std::to_string(d) + " is listed twice");
    out.push_back(d);
  }
  return out;
}

// Resolves "ops" (a preset name, a comma-separated list, or a JSON array of op strings).
nlohmann::json normalise_user_config(const nlohmann::json& user) {
  if (!user.is_object() || !user.contains("ops") || !user["ops"].is_array()) return user;
  nlohmann::json out = user;
  std::string joined;
  for (const auto& op : user["ops"]) {
    if (!op.is_string())
      throw ConfigError(std::string(kId) + ": config key 'ops' = " + user["ops"].dump() + ": op " +
                        op.dump() + " is not a string such as \"+1\"");
    joined += (joined.empty() ? "" : ",") + op.get<std::string>();
  }
  if (joined.empty())
    throw ConfigError(std::string(kId) + ": config key 'ops' = [] is an empty op list");
  out["ops"] = joined;
  return out;
}

}  // namespace

int32_t MnistOp::apply(int32_t digit) const {
  switch (kind) {
    case '+':
      return (digit + operand) % kMnistDigits;
    case '-':
      return (digit - operand + kMnistDigits) % kMnistDigits;
    default:
      return digit * operand % kMnistDigits;
  }
}

std::string MnistOp::text() const { return std::string(1, kind) + std::to_string(operand); }

std::vector<MnistOp> parse_mnist_ops(const std::string& text) {
  const std::string where = std::string(kId) + ": config key 'ops' = \"" + text + "\"";
  std::string list = text;
  if (text == "linear") list = "-1,+1";
  if (text == "linear4") list = "-1,+1,-1,+1";
  if (text == "complex") list = "+0,+1,*2,*3";
  std::vector<MnistOp> ops;
  std::size_t pos = 0;
  for (;;) {
    const std::size_t comma = list.find(',', pos);
    const std::string item =
        trim(list.substr(pos, comma == std::string::npos ? comma : comma - pos));
    // One op: a sign, then a single operand 0-9.
    if (item.empty())
      throw ConfigError(where +
                        ": empty op (expected a preset linear, linear4, complex, or "
                        "ops such as \"+1,-1,*2\")");
    const char kind = item[0];
    if (kind != '+' && kind != '-' && kind != '*')
      throw ConfigError(where + ": op \"" + item + "\" is not +k, -k or *k (or a preset " +
                        "linear, linear4, complex)");
    const std::string num = trim(item.substr(1));
    if (num.empty() || num.size() > 9 ||
        !std::all_of(num.begin(), num.end(), [](char c) { return c >= '0' && c <= '9'; }))
      throw ConfigError(where + ": op \"" + item + "\" needs an integer operand 0-9");
    const long k = std::stol(num);
    if (k > 9)
      throw ConfigError(where + ": operand " + num + " of op \"" + item +
                        "\" is out of range [0, 9]");
    ops.push_back({kind, static_cast<int32_t>(k)});
    if (comma == std::string::npos) break;
    pos = comma + 1;
  }
  return ops;
}

EnvSpec mnist_game_spec(const nlohmann::json& user_config) {
  EnvSpec spec = common_env_spec(kId, defaults(), 100, normalise_user_config(user_config));
  const auto ops = parse_mnist_ops(config_string(kId, spec.config, "ops"));
  parse_targets(spec.config["targets"]);
  const MnistObs obs = parse_obs(config_string(kId, spec.config, "obs"));
  const std::string split = config_string(kId, spec.config, "split");
  if (split != "train" && split != "t10k")
    throw ConfigError(std::string(kId) + ": config key 'split' = \"" + split +
                      "\", expected \"train\" or \"t10k\"");

  std::vector<std::string> names;
  for (const MnistOp& op : ops) names.push_back(op.text());
  set_discrete_actions(spec, std::move(names));
  // Index range is the pool size, known after loading (make_mnist_game fills it in).
  switch (obs) {
    case MnistObs::Pixels:
      spec.observation = {"pixels", DType::UInt8, {kMnistSide, kMnistSide}, 0, 255};
      break;
    case MnistObs::Index:
      spec.observation = {"image", DType::Int32, {}, 0, 0};
      break;
    case MnistObs::Digit:
      spec.observation = {"digit", DType::Int32, {}, 0, 9};
      break;
  }
  ArraySpec goal = spec.observation;
  goal.name = "goal";
  spec.outputs = {goal};
  spec.info_keys = {"digit", "image", "goal_digit", "goal_image"};
  // Per step: action (4 B read), digit (4+4), goal (4), image id (4 written), the id table
  // (4 read), seed and episode counters of the generator (8+4), reward (4), flags (1+1),
  // episode return and length (4+4 read and written), pending (1). Pixels mode adds reading the
  // image from the pool and writing it into the observation row (784 + 784).
  spec.bytes_per_step = 4 + 8 + 4 + 4 + 4 + 12 + 4 + 2 + 16 + 1;
  if (obs == MnistObs::Pixels) spec.bytes_per_step += 2.0 * kMnistImageBytes;
  return spec;
}

std::shared_ptr<const MnistImagePool> make_mnist_pool(const MnistSet& set) {
  if (set.images.rows != kMnistSide || set.images.cols != kMnistSide)
    throw FileError(set.source + ": images are " + std::to_string(set.images.rows) + "x" +
                    std::to_string(set.images.cols) + ", the MNIST game needs 28x28");
  if (set.images.count >= (1 << 28))
    throw FileError(set.source + ": " + std::to_string(set.images.count) +
                    " images, at most 2^28 - 1 supported");
  auto pool = std::make_shared<MnistImagePool>();
  pool->count = set.images.count;
  pool->source = set.source;
  pool->pixels = AlignedBuffer<uint8_t>(set.images.pixels.size());
  std::copy(set.images.pixels.begin(), set.images.pixels.end(), pool->pixels.data());
  pool->labels = AlignedBuffer<uint8_t>(set.labels.size());
  std::copy(set.labels.begin(), set.labels.end(), pool->labels.data());

  // Ids grouped by label (a counting sort, stable), with each digit's range.
  std::array<int32_t, kMnistDigits> counts{};
  for (uint8_t l : set.labels) ++counts[l];
  for (int32_t d = 0; d < kMnistDigits; ++d) {
    if (counts[d] == 0)
      throw FileError(set.source + ": no image of digit " + std::to_string(d) +
                      "; the MNIST game needs every digit");
    pool->digit_begin[d + 1] = pool->digit_begin[d] + counts[d];
  }
  pool->ids_by_digit = AlignedBuffer<int32_t>(set.labels.size());
  auto fill = pool->digit_begin;
  for (int32_t k = 0; k < pool->count; ++k) pool->ids_by_digit[fill[set.labels[k]]++] = k;
  return pool;
}

std::shared_ptr<const MnistImagePool> load_mnist_pool(const std::string& data_dir,
                                                      const std::string& split) {
  const MnistPaths paths = find_mnist(data_dir, split);
  namespace fs = std::filesystem;
  std::error_code ec;
  const auto t1 = fs::last_write_time(paths.images, ec).time_since_epoch().count();
  const auto t2 = fs::last_write_time(paths.labels, ec).time_since_epoch().count();
  const std::string key = fs::absolute(paths.images).string() + "|" +
                          fs::absolute(paths.labels).string() + "|" + std::to_string(t1) + "|" +
                          std::to_string(t2);
  // One pool per file pair while some env holds it.
  static std::mutex mutex;
  static std::map<std::string, std::weak_ptr<const MnistImagePool>> cache;
  std::lock_guard lock(mutex);
  if (auto hit = cache[key].lock()) return hit;
  auto pool = make_mnist_pool(load_mnist(paths));
  cache[key] = pool;
  return pool;
}

MnistGameModel build_mnist_game_model(const EnvSpec& spec,
                                      std::shared_ptr<const MnistImagePool> pool) {
  const auto ops = parse_mnist_ops(config_string(kId, spec.config, "ops"));
  MnistGameModel model;
  model.pool = std::move(pool);
  model.num_actions = static_cast<int32_t>(ops.size());
  model.next = AlignedBuffer<int32_t>(kMnistDigits * ops.size());
  for (int32_t d = 0; d < kMnistDigits; ++d)
    for (std::size_t a = 0; a < ops.size(); ++a) model.next[d * ops.size() + a] = ops[a].apply(d);
  model.targets = parse_targets(spec.config["targets"]);
  mnist_pack_step_table(model);
  return model;
}

std::unique_ptr<BatchEnv> make_mnist_game(const nlohmann::json& user_config, int64_t num_envs,
                                          AutoresetMode mode) {
  const EnvSpec spec = mnist_game_spec(user_config);
  return make_mnist_game_on_pool(user_config, num_envs, mode,
                                 load_mnist_pool(config_string(kId, spec.config, "data_dir"),
                                                 config_string(kId, spec.config, "split")));
}

std::unique_ptr<BatchEnv> make_mnist_game_on_pool(const nlohmann::json& user_config,
                                                  int64_t num_envs, AutoresetMode mode,
                                                  std::shared_ptr<const MnistImagePool> pool) {
  EnvSpec spec = mnist_game_spec(user_config);
  const MnistObs obs = parse_obs(config_string(kId, spec.config, "obs"));
  if (obs == MnistObs::Index) {
    spec.observation.high = pool->count - 1;
    spec.outputs[0].high = pool->count - 1;
  }
  auto model = build_mnist_game_model(spec, std::move(pool));
  switch (obs) {
    case MnistObs::Pixels:
      return std::make_unique<VectorEnv<MnistGameEnv<MnistObs::Pixels>>>(std::move(spec), num_envs,
                                                                         mode, std::move(model));
    case MnistObs::Index:
      return std::make_unique<VectorEnv<MnistGameEnv<MnistObs::Index>>>(std::move(spec), num_envs,
                                                                        mode, std::move(model));
    case MnistObs::Digit:
      break;
  }
  return std::make_unique<VectorEnv<MnistGameEnv<MnistObs::Digit>>>(std::move(spec), num_envs, mode,
                                                                    std::move(model));
}

}  // namespace shoal
