#include "io/mnist_files.h"

#include <array>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/rng.h"
#include "io/text_file.h"

namespace shoal {
namespace fs = std::filesystem;

namespace {

constexpr int kSide = 28;
constexpr int kPixels = kSide * kSide;

std::string first_existing(const fs::path& dir, const std::vector<std::string>& names) {
  for (const auto& name : names) {
    const fs::path p = dir / name;
    if (fs::is_regular_file(p)) return p.string();
  }
  return {};
}

}  // namespace

// Set before main by consumers of an installed package (batch_envs/registry.h); read after.
std::string& installed_data_dir_storage() {
  static std::string dir;
  return dir;
}

void register_installed_data_dir(const std::string& dir) { installed_data_dir_storage() = dir; }

const std::string& installed_data_dir() { return installed_data_dir_storage(); }

MnistPaths mnist_paths_in(const std::string& dir, const std::string& split) {
  auto spellings = [&](const std::string& kind, const std::string& format) {
    const std::string dash = split + "-" + kind + "-" + format;
    const std::string dot = split + "-" + kind + "." + format;
    return std::vector<std::string>{dash, dash + ".gz", dot, dot + ".gz"};
  };
  return {first_existing(dir, spellings("images", "idx3-ubyte")),
          first_existing(dir, spellings("labels", "idx1-ubyte"))};
}

MnistPaths find_mnist(const std::string& dir, const std::string& split) {
  if (split != "train" && split != "t10k")
    throw ConfigError("MNIST split '" + split + "', expected \"train\" or \"t10k\"");
  std::vector<std::string> dirs;
  if (!dir.empty()) {
    dirs.push_back(dir);
  } else {
    if (const char* env = std::getenv("SHOAL_MNIST_DIR"); env != nullptr && *env != 0)
      dirs.emplace_back(env);
    // An installed package: where its consumers say it is, then where it was installed to.
    if (!installed_data_dir().empty()) dirs.push_back(installed_data_dir() + "/mnist");
    dirs.emplace_back(SHOAL_INSTALL_MNIST_DIR);
    dirs.emplace_back(SHOAL_SOURCE_MNIST_DIR);
  }
  std::string tried;
  for (const auto& d : dirs) {
    const auto paths = mnist_paths_in(d, split);
    if (!paths.images.empty() && !paths.labels.empty()) return paths;
    tried += (tried.empty() ? "" : ", ") + d;
  }
  // The installed Python package has no scripts/: its module python/shoal/data.py does the same.
  throw FileError("MNIST data set (" + split + "-images-idx3-ubyte and " + split +
                  "-labels-idx1-ubyte, optionally .gz) not found in " + tried +
                  ". Fetch the default set with `" + kMnistFetchCommand +
                  "` in the shoal source tree (`python3 -m shoal.data fetch-mnist"
                  "` for the installed Python package), or point the env's \"data_dir\" "
                  "config key or SHOAL_MNIST_DIR at a directory holding the MNIST IDX files");
}

MnistSet load_mnist(const MnistPaths& paths) {
  MnistSet set;
  set.source = paths.images;
  set.images = read_idx_images(paths.images);
  set.labels = read_idx_labels(paths.labels);
  if (static_cast<std::size_t>(set.images.count) != set.labels.size())
    throw FileError(paths.images + " holds " + std::to_string(set.images.count) + " images but " +
                    paths.labels + " holds " + std::to_string(set.labels.size()) + " labels");
  for (std::size_t k = 0; k < set.labels.size(); ++k)
    if (set.labels[k] > 9)
      throw FileError(paths.labels + ": label " + std::to_string(set.labels[k]) + " of image " +
                      std::to_string(k) + " is outside 0-9");
  return set;
}

MnistSet convert_mnist_json(const std::string& package_dir) {
  // Each digit's file, pixels scaled to bytes.
  std::vector<std::vector<uint8_t>> by_digit(10);
  for (int d = 0; d < 10; ++d) {
    const std::string path =
        (fs::path(package_dir) / "src" / "digits" / (std::to_string(d) + ".json")).string();
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(read_text_file(path));
    } catch (const nlohmann::json::exception& e) {
      throw FileError(path + ": not valid JSON: " + e.what());
    }
    if (!j.is_object() || !j.contains("data") || !j["data"].is_array())
      throw FileError(path + ": expected an object {\"data\": [numbers]}");
    const auto& data = j["data"];
    if (data.size() % kPixels != 0)
      throw FileError(path + ": " + std::to_string(data.size()) +
                      " values, not a multiple of 784 (28x28 images)");
    auto& out = by_digit[d];
    out.reserve(data.size());
    for (std::size_t k = 0; k < data.size(); ++k) {
      const double x = data[k].is_number() ? data[k].get<double>() : -1.0;
      if (!(x >= 0.0 && x <= 1.0))
        throw FileError(path + ": value " + data[k].dump() + " at index " + std::to_string(k) +
                        " is not a number in [0, 1]");
      out.push_back(static_cast<uint8_t>(std::lround(255.0 * x)));
    }
  }

  // One list of (digit, index) in a fixed shuffled order (Fisher-Yates on a fixed seed).
  std::vector<std::pair<int, int>> order;
  for (int d = 0; d < 10; ++d)
    for (std::size_t k = 0; k < by_digit[d].size() / kPixels; ++k)
      order.emplace_back(d, static_cast<int>(k));
  CounterRng rng(0x6d6e697374ull, 0, 0);
  for (std::size_t k = order.size(); k > 1; --k)
    std::swap(order[k - 1], order[rng.uniform_int(static_cast<uint32_t>(k))]);

  MnistSet set;
  set.source = package_dir;
  set.images.count = static_cast<int32_t>(order.size());
  set.images.rows = set.images.cols = kSide;
  set.images.pixels.reserve(order.size() * kPixels);
  for (const auto& [d, k] : order) {
    const auto* p = by_digit[d].data() + static_cast<std::size_t>(k) * kPixels;
    set.images.pixels.insert(set.images.pixels.end(), p, p + kPixels);
    set.labels.push_back(static_cast<uint8_t>(d));
  }
  return set;
}

MnistPaths write_mnist(const std::string& dir, const std::string& split, const MnistSet& set) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw FileError(dir + ": cannot create directory: " + ec.message());
  MnistPaths paths{(fs::path(dir) / (split + "-images-idx3-ubyte")).string(),
                   (fs::path(dir) / (split + "-labels-idx1-ubyte")).string()};
  write_idx_images(paths.images, set.images);
  write_idx_labels(paths.labels, set.labels);
  return paths;
}

}  // namespace shoal
