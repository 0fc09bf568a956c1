#include "learners/world_model/split.h"

#include <array>
#include <filesystem>

#include "core/error.h"
#include "envs/mnist_game/env.h"

namespace shoal::wm {

bool is_split_name(const std::string& name) {
  return name == "auto" || name == "t10k" || name == "holdout" || name == "none";
}

std::shared_ptr<const MnistImagePool> evaluation_pool(const DataSplit& split,
                                                      const std::string& images) {
  if (images == "held-out") return split.eval;
  if (images == "trained") return split.train;
  throw InvalidArgument("images '" + images +
                        "': expected held-out (the split's evaluation images) or trained (the "
                        "images the model trained on)");
}

std::pair<MnistSet, MnistSet> holdout_split(const MnistSet& set) {
  std::pair<MnistSet, MnistSet> parts;
  auto& [train, held] = parts;
  for (MnistSet* s : {&train, &held}) {
    s->images.rows = set.images.rows;
    s->images.cols = set.images.cols;
  }
  train.source = set.source + " (holdout split: trained part)";
  held.source = set.source + " (holdout split: every " + std::to_string(kHoldoutEvery) +
                "th image of each digit)";
  // Count each digit's images in file order; the kHoldoutEvery-th, 2 kHoldoutEvery-th, ... go
  // to the held-out part.
  const std::int64_t bytes = std::int64_t{set.images.rows} * set.images.cols;
  std::array<std::int64_t, kMnistDigits> seen{};
  for (std::size_t k = 0; k < set.labels.size(); ++k) {
    const std::uint8_t d = set.labels[k];
    MnistSet& to = (++seen[d] % kHoldoutEvery == 0) ? held : train;
    to.labels.push_back(d);
    const auto* img = set.images.pixels.data() + static_cast<std::int64_t>(k) * bytes;
    to.images.pixels.insert(to.images.pixels.end(), img, img + bytes);
    ++to.images.count;
  }
  for (std::int32_t d = 0; d < kMnistDigits; ++d)
    if (seen[d] < kHoldoutEvery)
      throw FileError(set.source + ": digit " + std::to_string(d) + " has " +
                      std::to_string(seen[d]) + " images; the holdout split needs at least " +
                      std::to_string(kHoldoutEvery) + " of each digit");
  return parts;
}

DataSplit load_data_split(const std::string& data_dir, const std::string& name) {
  if (!is_split_name(name))
    throw ConfigError("worldmodel: config key 'split' = \"" + name +
                      "\", expected \"auto\", \"t10k\", \"holdout\" or \"none\"");
  const MnistPaths train = find_mnist(data_dir, "train");
  // The test set counts only where it lies beside the train files found.
  const std::string dir = std::filesystem::path(train.images).parent_path().string();
  const MnistPaths test = mnist_paths_in(dir, "t10k");
  const bool have_test = !test.images.empty() && !test.labels.empty();
  DataSplit s;
  s.name = name == "auto" ? (have_test ? "t10k" : "holdout") : name;
  if (s.name == "t10k") {
    if (!have_test)
      throw FileError(
          "worldmodel: split \"t10k\" needs t10k-images-idx3-ubyte and "
          "t10k-labels-idx1-ubyte (optionally .gz) in " +
          dir + ", beside the train files; use split \"holdout\" without them");
    s.train = load_mnist_pool(data_dir, "train");
    s.eval = load_mnist_pool(dir, "t10k");
  } else if (s.name == "holdout") {
    const auto [trained, held] = holdout_split(load_mnist(train));
    s.train = make_mnist_pool(trained);
    s.eval = make_mnist_pool(held);
  } else {
    s.train = s.eval = load_mnist_pool(data_dir, "train");
  }
  return s;
}

}  // namespace shoal::wm
