// libFuzzer target: env configs. The first byte picks a registered env id; the rest is JSON
// text, parsed and passed to make_env (config merge, key/type/range checks, model building) for
// a batch of 3 envs, which is then reset and stepped. Any input must either run or throw one of
// shoal's errors (ConfigError, FileError, InvalidArgument); anything else (a JSON library
// exception escaping, a crash, UB) is a finding. MnistGame-v0 reads a tiny synthetic data set
// (its "data_dir" is replaced), so that each input is fast.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include "batch_envs/registry.h"
#include "core/error.h"
#include "fuzz_util.h"
#include "io/mnist_files.h"

namespace {

std::string g_mnist_dir;

// 40 images of 28 x 28 with labels 0-9, in both splits.
void write_tiny_mnist() {
  shoal::MnistSet set;
  set.images.count = 40;
  set.images.rows = 28;
  set.images.cols = 28;
  set.images.pixels.resize(40 * 28 * 28);
  for (std::size_t k = 0; k < set.images.pixels.size(); ++k)
    set.images.pixels[k] = static_cast<uint8_t>(k * 37);
  for (int i = 0; i < 40; ++i) set.labels.push_back(static_cast<uint8_t>(i % 10));
  g_mnist_dir = std::filesystem::path(shoal::fuzz::scratch_path("x")).parent_path() / "mnist";
  shoal::write_mnist(g_mnist_dir, "train", set);
  shoal::write_mnist(g_mnist_dir, "t10k", set);
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  write_tiny_mnist();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace shoal;
  if (size < 1) return 0;
  static const auto ids = registered_envs();
  const std::string& id = ids[data[0] % ids.size()];
  auto config = nlohmann::json::parse(data + 1, data + size, nullptr, /*allow_exceptions=*/false);
  if (config.is_discarded()) return 0;
  if (id == "MnistGame-v0" && config.is_object()) config["data_dir"] = g_mnist_dir;
  try {
    MakeOptions options;
    options.num_envs = 3;
    options.config = config;
    auto env = make_env(id, options);
    fuzz::exercise(*env, 8);
  } catch (const shoal::Error&) {
  }
  return 0;
}
