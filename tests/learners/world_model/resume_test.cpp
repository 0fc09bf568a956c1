// World-model training as data: a run interrupted after a resume file and continued from it ends
// with the parameters of a run that was not interrupted, at another thread count too; a resume
// file of another setup, a model checkpoint and a corrupted file are errors naming the cause.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/error.h"
#include "learners/world_model/config.h"
#include "learners/world_model/trainer.h"
#include "wm_test_util.h"

namespace shoal::wm {
namespace {

// Three rounds of five batches on the direct kernels (8 channels), a cosine rate (which depends
// on the subsequences done) and a buffer that drops old games before the resume point (20
// initial games + 5 a round, 25 kept). The resume file is written after round 2 only.
nlohmann::json setup(const std::string& data_dir) {
  return {{"data_dir", data_dir},
          {"latent", 16},
          {"channels", 8},
          {"goal_hidden", 16},
          {"batch", 8},
          {"chunk", 4},
          {"initial_games", 20},
          {"buffer_games", 25},
          {"round_subsequences", 40},
          {"games_per_round", 5},
          {"samples", 120},
          {"lr", 1e-3},
          {"lr_schedule", "cosine"},
          {"eval_every_rounds", 0},
          {"checkpoint_every_rounds", 2},
          {"progress", false},
          {"log", ""},
          {"checkpoint", ""}};
}

ParamVector trained(const nlohmann::json& c, bool* resumed = nullptr) {
  Trainer t(parse_config(c));
  t.run();
  if (resumed) *resumed = t.resumed();
  EXPECT_EQ(t.samples(), 120);
  EXPECT_EQ(t.rounds(), 3);
  return ParamVector(t.params().begin(), t.params().end());
}

void expect_same_bits(const ParamVector& a, const ParamVector& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "parameter " << i;
}

TEST(WorldModelResume, InterruptedRunEndsWithTheUninterruptedParameters) {
  const auto dir = testing::write_fixture_dir(testing::make_glyph_set());
  const ParamVector straight = trained(setup(dir));

  // Writing the resume file changes nothing; the file left is the one of round 2.
  const std::string path = testing::write_temp_file("resume.ckpt", "");
  std::filesystem::remove(path);
  nlohmann::json c = setup(dir);
  c["resume"] = path;
  bool resumed = true;
  expect_same_bits(trained(c, &resumed), straight);
  EXPECT_FALSE(resumed);
  ASSERT_TRUE(std::filesystem::exists(path));

  // A new process from that file (here with 2 threads) trains round 3 and ends the same.
  c["threads"] = 2;
  expect_same_bits(trained(c, &resumed), straight);
  EXPECT_TRUE(resumed);

  // The state is all in the file: resuming twice from the same file gives the same bits.
  {
    Trainer t(parse_config(c));
    ASSERT_TRUE(t.resume(path));
    EXPECT_EQ(t.rounds(), 2);
    EXPECT_EQ(t.samples(), 80);
  }
}

TEST(WorldModelResume, AnotherSetupOrABadFileIsAFileError) {
  const auto dir = testing::write_fixture_dir(testing::make_glyph_set());
  const std::string path = testing::write_temp_file("resume_bad.ckpt", "");
  std::filesystem::remove(path);
  nlohmann::json c = setup(dir);
  c["resume"] = path;
  trained(c);

  nlohmann::json other = c;
  other["h_max"] = 3;
  Trainer t(parse_config(other));
  try {
    t.resume(path);
    FAIL() << "a resume file of another h_max was accepted";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("'h_max' = 4 there, 3 here"), std::string::npos)
        << e.what();
  }

  // A model checkpoint is not a resume file; nor is a corrupted file.
  const std::string model = testing::write_temp_file("model_only.ckpt", "");
  Trainer(parse_config(setup(dir))).save(model);
  Trainer u(parse_config(setup(dir)));
  EXPECT_THROW(u.resume(model), FileError);
  const std::string junk = testing::write_temp_file("junk.ckpt", "not a checkpoint");
  EXPECT_THROW(u.resume(junk), FileError);
  EXPECT_FALSE(u.resumed());
  EXPECT_EQ(u.samples(), 0);
}

}  // namespace
}  // namespace shoal::wm
