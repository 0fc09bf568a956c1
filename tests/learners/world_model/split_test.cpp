// The data split of the world model: which images are trained on and which are evaluated on.
// The holdout rule (every 5th image of each digit, in file order) is checked against indices
// worked out by hand; the parts must be disjoint, cover the set and not depend on anything but
// the file; "auto" must pick the t10k files when they are there; a trainer must only ever draw
// training games from the trained-on part.
#include "learners/world_model/split.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <string>

#include "core/error.h"
#include "envs/mnist_game/mnist_env_util.h"
#include "learners/world_model/trainer.h"
#include "wm_test_util.h"

namespace shoal::wm {
namespace {

// The fixture's images carry their id in pixels 1 and 2 (envs/mnist_game/mnist_env_util.h).
std::int32_t fixture_id(const std::uint8_t* img) { return img[1] | (img[2] << 8); }

std::set<std::int32_t> ids_of(const MnistSet& s) {
  std::set<std::int32_t> ids;
  for (std::int32_t k = 0; k < s.images.count; ++k)
    ids.insert(fixture_id(s.images.pixels.data() + std::int64_t{k} * kMnistImageBytes));
  return ids;
}

std::set<std::string> images_of(const MnistImagePool& p) {
  std::set<std::string> out;
  for (std::int32_t k = 0; k < p.count; ++k) {
    const auto* img = p.pixels.data() + std::int64_t{k} * kMnistImageBytes;
    out.insert(std::string(img, img + kMnistImageBytes));
  }
  return out;
}

// The fixture labels image k with 3k mod 10, 6 images per digit: digit d's images are
// k = (7d mod 10) + 10 i for i = 0..5, so each digit's 5th image (i = 4) is image 40..49.
TEST(DataSplit, HoldoutTakesEveryFifthImageOfEachDigit) {
  const MnistSet set = testing::make_fixture_set(6);
  const auto [train, held] = holdout_split(set);
  std::set<std::int32_t> expected;
  for (std::int32_t k = 40; k < 50; ++k) expected.insert(k);
  EXPECT_EQ(ids_of(held), expected);
  EXPECT_EQ(held.images.count, 10);
  EXPECT_EQ(train.images.count, 50);
  // Disjoint, and together every image once, each with its own label.
  std::set<std::int32_t> all = ids_of(train);
  for (std::int32_t id : ids_of(held)) EXPECT_TRUE(all.insert(id).second) << "image " << id;
  EXPECT_EQ(all.size(), 60u);
  for (const MnistSet* s : {&train, &held})
    for (std::int32_t k = 0; k < s->images.count; ++k) {
      const auto id = fixture_id(s->images.pixels.data() + std::int64_t{k} * kMnistImageBytes);
      EXPECT_EQ(s->labels[k], id * 3 % 10);
    }
  // Deterministic: the same parts again, in the same order.
  const auto [train2, held2] = holdout_split(set);
  EXPECT_EQ(train2.images.pixels, train.images.pixels);
  EXPECT_EQ(held2.labels, held.labels);
}

TEST(DataSplit, HoldoutNeedsFiveImagesOfEachDigit) {
  const std::string msg =
      testing::error_message<FileError>([] { holdout_split(testing::make_fixture_set(4)); });
  EXPECT_NE(msg.find("digit 0 has 4 images"), std::string::npos) << msg;
}

TEST(DataSplit, AutoUsesTheTestFilesWhenTheyAreThere) {
  const auto dir = testing::write_fixture_dir(testing::make_fixture_set(6));
  // The folder outlives a test run: no t10k files from an earlier one.
  for (const char* f : {"t10k-images-idx3-ubyte", "t10k-labels-idx1-ubyte"})
    std::filesystem::remove(std::filesystem::path(dir) / f);
  const DataSplit auto_holdout = load_data_split(dir, "auto");
  EXPECT_EQ(auto_holdout.name, "holdout");
  EXPECT_EQ(auto_holdout.train->count, 50);
  EXPECT_EQ(auto_holdout.eval->count, 10);
  EXPECT_EQ(evaluation_pool(auto_holdout, "held-out"), auto_holdout.eval);
  EXPECT_EQ(evaluation_pool(auto_holdout, "trained"), auto_holdout.train);
  EXPECT_NE(testing::error_message<InvalidArgument>([&] {
              evaluation_pool(auto_holdout, "test");
            }).find("images 'test'"),
            std::string::npos);
  const DataSplit none = load_data_split(dir, "none");
  EXPECT_EQ(none.train, none.eval);
  EXPECT_EQ(none.train->count, 60);
  const std::string msg = testing::error_message<FileError>([&] { load_data_split(dir, "t10k"); });
  EXPECT_NE(msg.find("t10k-images-idx3-ubyte"), std::string::npos) << msg;
  EXPECT_NE(testing::error_message<ConfigError>([&] {
              load_data_split(dir, "test");
            }).find("'split' = \"test\""),
            std::string::npos);

  // With t10k files beside the train files, "auto" trains on all of train, evaluates on t10k.
  write_mnist(dir, "t10k", testing::make_glyph_set(3));
  for (const char* name : {"auto", "t10k"}) {
    const DataSplit s = load_data_split(dir, name);
    EXPECT_EQ(s.name, "t10k");
    EXPECT_EQ(s.train->count, 60);
    EXPECT_EQ(s.eval->count, 30);
  }
}

// A trainer's games come from the trained-on images only; its evaluation games from the others.
TEST(DataSplit, TrainerDrawsTrainingAndEvaluationGamesFromDisjointImages) {
  const auto dir = testing::write_fixture_dir(testing::make_glyph_set(12));
  const nlohmann::json c = {{"data_dir", dir},   {"latent", 16},        {"channels", 4},
                            {"goal_hidden", 16}, {"initial_games", 10}, {"progress", false},
                            {"log", ""},         {"checkpoint", ""}};
  Trainer t(parse_config(c));
  EXPECT_EQ(t.config().split, "holdout");
  const auto train = images_of(t.source().pool()), eval = images_of(t.eval_source().pool());
  EXPECT_EQ(t.source().pool().count, 100);
  EXPECT_EQ(t.eval_source().pool().count, 20);
  for (const auto& img : eval)
    EXPECT_EQ(train.count(img), 0u) << "an evaluation image is trained on";
  // Every image id of a training game is an id of the trained-on pool, and the reverse for
  // the evaluation games.
  for (const auto& g : t.source().random_games(50, 3)) {
    for (auto id : g.images) ASSERT_LT(id, t.source().pool().count);
    ASSERT_LT(g.goal_image, t.source().pool().count);
  }
  auto env = t.eval_source().make_batch(50, 9);
  for (auto id : env->observation<std::int32_t>()) {
    const auto* img = t.eval_source().pool().pixels.data() + std::int64_t{id} * kMnistImageBytes;
    EXPECT_EQ(train.count(std::string(img, img + kMnistImageBytes)), 0u);
  }
  // The checkpoint records the resolved split; one written without a split loads as "none".
  const auto path = testing::write_temp_file("model.ckpt", "");
  t.save(path);
  EXPECT_EQ(load_world_model(path).config.split, "holdout");
  auto ck = t.checkpoint();
  ck.meta["config"].erase("split");
  nn::save_checkpoint(path, ck);
  EXPECT_EQ(load_world_model(path).config.split, "none");
}

}  // namespace
}  // namespace shoal::wm
