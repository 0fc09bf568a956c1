// The world model's gradients (finite differences on E, T, G and the whole sequence loss), the
// data-parallel batch (bit-identical for 1 and 2 threads) and config validation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "learners/nn/grad_check.h"
#include "learners/world_model/config.h"
#include "learners/world_model/trainer.h"
#include "wm_test_util.h"

namespace shoal::wm {
namespace {

// A hand-made batch over 12 random images: mixed lengths, padding, goals at several offsets, on
// a model with `Channels` conv channels.
template <int64_t Channels>
struct GradCase : ::testing::Test {
  WorldModel model{ModelShape{4, 16, Channels, 16}};
  ParamVector params = testing::random_params(model, 11);
  std::vector<uint8_t> pixels = std::vector<uint8_t>(12 * 784);
  SequenceBatch batch;
  LossOptions options{0.7f, false};
  void SetUp() override {
    CounterRng rng(1, 0, 0, RngStream::Bench);
    for (auto& p : pixels) p = static_cast<uint8_t>(rng.uniform_int(256));
    const int64_t n = 4, h = 3;
    batch.resize(n, h);
    const int64_t lengths[n] = {3, 1, 2, 3};
    for (int64_t b = 0; b < n; ++b) {
      batch.goal_image[b] = static_cast<int32_t>(rng.uniform_int(12));
      for (int64_t j = 0; j <= lengths[b]; ++j)
        batch.obs[b * (h + 1) + j] = static_cast<int32_t>(rng.uniform_int(12));
      for (int64_t j = 0; j < lengths[b]; ++j) {
        batch.actions[b * h + j] = static_cast<int32_t>(rng.uniform_int(4));
        batch.weight[b * h + j] = 1;
      }
      batch.goal[b * h + lengths[b] - 1] = b % 2 ? 1.0f : 0.0f;
    }
  }
  double loss() {
    LossWorkspace ws;
    return model
        .sequence_loss(params.data(), pixels.data(), batch, 0, batch.size, 0.1f, options, nullptr,
                       ws)
        .total();
  }
  ParamVector grads() {
    ParamVector g(params.size(), 0.0f);
    LossWorkspace ws;
    model.sequence_loss(params.data(), pixels.data(), batch, 0, batch.size, 0.1f, options, g.data(),
                        ws);
    return g;
  }
  void check(int64_t begin, int64_t end, int64_t samples) {
    const auto g = grads();
    const auto r = nn::check_gradients(
        std::span(params).subspan(begin, end - begin),
        std::span<const float>(g).subspan(begin, end - begin), [&] { return loss(); }, samples,
        1e-2f, 1e-3);
    EXPECT_GT(r.checked, 0);
    EXPECT_LT(r.max_error, 2e-2) << "worst index " << begin + r.worst_index;
  }
};

// 4 channels: the encoder on im2col + GEMM; 8: on the direct kernels.
using GradFixture = GradCase<4>;
using DirectGradFixture = GradCase<8>;

TEST_F(GradFixture, Encoder) { check(0, model.encoder_end(), 150); }
TEST_F(GradFixture, Transition) { check(model.encoder_end(), model.transition_end(), 150); }
TEST_F(GradFixture, GoalHead) { check(model.transition_end(), model.num_params(), 150); }
TEST_F(GradFixture, WholeSequenceLoss) { check(0, model.num_params(), 200); }
// With the consistency target held constant, only the encoder's gradient changes: T and G see
// the same gradient bit for bit, and E loses the part that flowed through the targets.
TEST_F(GradFixture, StopGradientOnlyCutsTheTargetPath) {
  const auto full = grads();
  options.stop_gradient = true;
  const auto stopped = grads();
  const auto e = model.encoder_end();
  EXPECT_EQ(0, std::memcmp(full.data() + e, stopped.data() + e, (full.size() - e) * 4));
  double diff = 0;
  for (int64_t i = 0; i < e; ++i) diff += std::abs(full[i] - stopped[i]);
  EXPECT_GT(diff, 1e-4);
}

TEST_F(DirectGradFixture, Encoder) {
  ASSERT_TRUE(model.direct_conv(0) && model.direct_conv(1) && model.direct_conv(2));
  check(0, model.encoder_end(), 150);
}
TEST_F(DirectGradFixture, WholeSequenceLoss) { check(0, model.num_params(), 200); }

TEST_F(GradFixture, PaddingDoesNotChangeTheLoss) {
  const double before = loss();
  // What sits in padded slots must not matter.
  batch.actions[1 * 3 + 2] = 3;
  batch.obs[1 * 4 + 3] = 5;
  EXPECT_EQ(before, loss());
}

TEST(WorldModelConfig, BadValuesAreConfigErrors) {
  const auto msg = [](nlohmann::json j) {
    return testing::error_message<ConfigError>([&] { parse_config(j); });
  };
  EXPECT_NE(msg({{"h_max", 0}}).find("'h_max' = 0 is out of range [1, 64]"), std::string::npos);
  EXPECT_NE(msg({{"lr", -1.0}}).find("'lr' = -1.0 must be > 0"), std::string::npos);
  EXPECT_NE(msg({{"hmax", 3}}).find("unknown config key 'hmax'"), std::string::npos);
  EXPECT_NE(msg({{"batch", "16"}}).find("'batch' = \"16\" must be an integer"), std::string::npos);
  EXPECT_NE(msg({{"ops", "+1,/2"}}).find("+1,/2"), std::string::npos);
  EXPECT_NE(msg({{"initial_games", 300}, {"buffer_games", 200}}).find("exceeds buffer_games"),
            std::string::npos);
  EXPECT_NE(msg({{"lr_schedule", "linear"}})
                .find("'lr_schedule' = \"linear\", expected \"constant\" or \"cosine\""),
            std::string::npos);
}

// The cosine schedule starts at lr, is at lr / 2 halfway through the budget and at 0 at its end
// (and past it); the constant one is lr throughout.
TEST(WorldModelConfig, LearningRateSchedules) {
  WorldModelConfig c = parse_config({{"lr", 2e-3}, {"samples", 1000}});
  EXPECT_EQ(scheduled_lr(c, 0), 2e-3);
  EXPECT_EQ(scheduled_lr(c, 999), 2e-3);
  c = parse_config({{"lr", 2e-3}, {"samples", 1000}, {"lr_schedule", "cosine"}});
  EXPECT_DOUBLE_EQ(scheduled_lr(c, 0), 2e-3);
  EXPECT_NEAR(scheduled_lr(c, 250), 2e-3 * (2 + std::sqrt(2.0)) / 4, 1e-15);
  EXPECT_NEAR(scheduled_lr(c, 500), 1e-3, 1e-15);
  EXPECT_NEAR(scheduled_lr(c, 1000), 0.0, 1e-15);
  EXPECT_NEAR(scheduled_lr(c, 5000), 0.0, 1e-15);
}

// A cosine run steps with the scheduled rate: each log line's rate is the one of the batch that
// ended there, and the last batches step with nearly none.
TEST(WorldModelTrainer, CosineRunStepsWithTheScheduledRate) {
  const auto dir = testing::write_fixture_dir(testing::make_glyph_set());
  const std::string log = testing::write_temp_file("train.jsonl", "");
  const nlohmann::json c = {{"data_dir", dir},
                            {"latent", 16},
                            {"channels", 4},
                            {"goal_hidden", 16},
                            {"batch", 8},
                            {"chunk", 4},
                            {"initial_games", 20},
                            {"samples", 8 * 400},
                            {"lr", 1e-3},
                            {"lr_schedule", "cosine"},
                            {"eval_every_rounds", 0},
                            {"progress", false},
                            {"log", log},
                            {"checkpoint", ""}};
  const WorldModelConfig config = parse_config(c);
  Trainer t(config);
  t.run();
  std::ifstream in(log);
  std::string line;
  std::vector<double> rates;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    if (j.at("event") != "train") continue;
    const std::int64_t samples = j.at("samples");
    EXPECT_EQ(j.at("lr").get<double>(),
              static_cast<double>(static_cast<float>(scheduled_lr(config, samples - 8))))
        << samples;
    rates.push_back(j.at("lr"));
  }
  ASSERT_EQ(rates.size(), 4u);  // a line every 100 batches
  EXPECT_NEAR(rates[1], 5e-4, 1e-5);
  EXPECT_LT(rates[3], 1e-7);
}

// Images the encoder takes for a batch, counted from the batch alone: in each chunk of `chunk`
// sequences with a real step, every sequence's start, its real steps and its goal image.
int64_t images_of(const SequenceBatch& batch, int64_t chunk) {
  int64_t images = 0;
  for (int64_t c0 = 0; c0 < batch.size; c0 += chunk) {
    int64_t in_chunk = 0, real = 0;
    for (int64_t b = c0; b < std::min(batch.size, c0 + chunk); ++b, in_chunk += 2)
      for (int64_t j = 0; j < batch.steps; ++j) real += batch.weight[b * batch.steps + j] > 0;
    if (real > 0) images += in_chunk + real;
  }
  return images;
}

// Batch gradients are summed over fixed chunks in chunk order: 1 and 2 threads give the same bits,
// and so do the parameters after a few optimizer steps; with the encoder on im2col + GEMM (4
// channels) and on the direct kernels (8). Each batch reports the images it encoded.
void expect_one_and_two_threads_bit_identical(int64_t channels) {
  const auto dir = testing::write_fixture_dir(testing::make_glyph_set());
  const auto make = [&](int threads) {
    nlohmann::json c = {{"data_dir", dir},     {"latent", 16},       {"channels", channels},
                        {"goal_hidden", 16},   {"batch", 12},        {"chunk", 4},
                        {"initial_games", 20}, {"threads", threads}, {"progress", false},
                        {"log", ""},           {"checkpoint", ""}};
    return std::make_unique<Trainer>(parse_config(c));
  };
  auto t1 = make(1), t2 = make(2);
  SequenceBatch batch;
  GameBuffer buffer(100);
  buffer.add(t1->source().random_games(20, 5));
  for (uint32_t i = 0; i < 3; ++i) {
    buffer.sample(12, 4, 9, i, batch);
    const auto s1 = t1->train_batch(batch);
    const auto s2 = t2->train_batch(batch);
    EXPECT_EQ(s1.loss.total(), s2.loss.total());
    EXPECT_EQ(s1.grad_norm, s2.grad_norm);
    EXPECT_EQ(s1.images, images_of(batch, 4));
    EXPECT_EQ(s2.images, s1.images);
    EXPECT_GT(s1.images, 2 * batch.size);
  }
  ASSERT_EQ(t1->params().size(), t2->params().size());
  for (std::size_t i = 0; i < t1->params().size(); ++i)
    ASSERT_EQ(t1->params()[i], t2->params()[i]) << "parameter " << i;
}

TEST(WorldModelTrainer, OneAndTwoThreadsAreBitIdentical) {
  expect_one_and_two_threads_bit_identical(4);
}
TEST(WorldModelTrainer, OneAndTwoThreadsAreBitIdenticalOnDirectKernels) {
  expect_one_and_two_threads_bit_identical(8);
}

TEST(WorldModelTrainer, CheckpointRoundTripAndBadFile) {
  const auto dir = testing::write_fixture_dir(testing::make_glyph_set());
  nlohmann::json c = {{"data_dir", dir},   {"latent", 16},        {"channels", 4},
                      {"goal_hidden", 16}, {"initial_games", 10}, {"progress", false},
                      {"log", ""},         {"checkpoint", ""}};
  Trainer t(parse_config(c));
  const auto path = testing::write_temp_file("model.ckpt", "");
  t.save(path);
  const auto loaded = load_world_model(path);
  ASSERT_EQ(loaded.params.size(), t.params().size());
  EXPECT_EQ(0, std::memcmp(loaded.params.data(), t.params().data(), loaded.params.size() * 4));
  EXPECT_EQ(loaded.config.latent, 16);
  const auto bad = testing::write_temp_file("bad.ckpt", "not a checkpoint");
  EXPECT_THROW(load_world_model(bad), FileError);
}

}  // namespace
}  // namespace shoal::wm
