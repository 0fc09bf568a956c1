#pragma once
// Which MNIST images the world model trains on and which it is evaluated on (docs/world_model.md,
// "Held-out evaluation"). A model evaluated on the images it trained on can score well by
// remembering images; the planner and NMI figures are meant for digits it never saw.
//
//   "t10k"    train on the data set's train files, evaluate on its t10k files (the official MNIST
//             test set), which must lie next to the train files.
//   "holdout" the train files alone, split by index: within each digit, in file order, every 5th
//             image (the 5th, 10th, ...) is held out for evaluation and the rest are trained on.
//             A digit with n images has floor(n / 5) held out: 1,996 of the default 10,000.
//   "auto"    "t10k" when the t10k files are there, else "holdout" (the default).
//   "none"    train and evaluate on all the train images (how models were trained before the
//             split existed; their checkpoints load as "none").

#include <cstdint>
#include <memory>
#include <string>
#include <utility>

#include "envs/mnist_game/image_pool.h"
#include "io/mnist_files.h"

namespace shoal::wm {

// Every 5th image of a digit is held out in the "holdout" split.
inline constexpr std::int32_t kHoldoutEvery = 5;

// The split names a config may give, "auto" included.
bool is_split_name(const std::string& name);

struct DataSplit {
  std::string name;  // "t10k", "holdout" or "none" ("auto" resolved)
  std::shared_ptr<const MnistImagePool> train, eval;
};

// The pool an evaluation draws its games from: "held-out" (split.eval, what every figure of
// docs/world_model.md uses) or "trained" (split.train, the images the model trained on: the
// test of how much of a gap the held-out digits explain). InvalidArgument naming `images`
// otherwise. For the "none" split both are the same images.
std::shared_ptr<const MnistImagePool> evaluation_pool(const DataSplit& split,
                                                      const std::string& images);

// The two pools of split `name` over the data set found for data_dir (find_mnist's search).
// ConfigError for an unknown name; FileError when "t10k" is asked for and its files are not next
// to the train files, or when a digit has fewer than kHoldoutEvery images for "holdout".
DataSplit load_data_split(const std::string& data_dir, const std::string& name);

// The "holdout" split of a loaded set: (trained on, held out), each image in exactly one, in
// file order. A pure function of the labels' order.
std::pair<MnistSet, MnistSet> holdout_split(const MnistSet& set);

}  // namespace shoal::wm
