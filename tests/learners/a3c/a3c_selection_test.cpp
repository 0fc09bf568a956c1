// Model selection in train_run: at every probe the parameters are scored by RunSpec::select and
// the best-scoring ones (the earliest of equals) are kept; a run interrupted after a resume
// checkpoint and started again selects what the uninterrupted run selects, and so does one
// started again after it finished (RunSpec::keep_final_checkpoint).
#include <gtest/gtest.h>

#include <filesystem>
#include <stdexcept>
#include <vector>

#include "core/error.h"
#include "learners/a3c/experiment.h"

namespace shoal::a3c {
namespace {

namespace fs = std::filesystem;

const std::string kTiny = std::string(SHOAL_TEST_DATA_DIR) + "/kong_tiny.csv";

// Probes at every chunk of 300 steps (k = 0 at step 0), a resume checkpoint after chunk 3.
RunSpec tiny_spec(const fs::path& dir) {
  RunSpec spec;
  spec.config = a3c_preset("mlp", {{"workers", 1},
                                   {"envs_per_worker", 4},
                                   {"rollout", 10},
                                   {"hidden", 32},
                                   {"icm_hidden", 32},
                                   {"lr", 3e-3},
                                   {"log_interval_s", 1e6},
                                   {"seed", 5},
                                   {"env", {{"maps", {kTiny}}, {"max_episode_steps", 30}}}});
  spec.max_steps = 3000;
  spec.curve_points = 10;
  spec.stop_at_threshold = false;
  spec.checkpoint_every = 900;
  spec.resume_path = (dir / "resume.ckpt").string();
  spec.probe_every = 300;
  spec.probe = [](std::span<const float>) { return 0.0; };
  return spec;
}

// The k-th selection score: the best (0.9) first at k = 5, after the checkpoint; equal scores
// later (k = 3, 7) must not replace the earlier one.
double score(int k) {
  const double v[] = {0.1, 0.6, 0.3, 0.6, 0.2, 0.9, 0.4, 0.9, 0.1, 0.2, 0.3, 0.3, 0.3};
  return v[k < 13 ? k : 12];
}

TEST(A3cSelection, KeepsTheEarliestBestParameters) {
  const auto dir = fs::temp_directory_path() / "shoal_a3c_selection";
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunSpec spec = tiny_spec(dir);
  std::vector<std::vector<float>> seen;
  spec.select = [&](std::span<const float> p) {
    seen.emplace_back(p.begin(), p.end());
    return score(static_cast<int>(seen.size()) - 1);
  };
  spec.selected_params_path = (dir / "selected.ckpt").string();
  const RunResult r = train_run(spec);
  ASSERT_GE(seen.size(), 8u);
  ASSERT_EQ(r.select_values.size(), r.probe_steps.size());
  EXPECT_EQ(r.selected_at, r.probe_steps[5]);
  EXPECT_EQ(r.selected_value, 0.9);
  EXPECT_EQ(r.selected_params, seen[5]);
  EXPECT_NE(r.selected_params, r.params) << "the final parameters are another point";
  EXPECT_EQ(load_params(spec.selected_params_path, parse_a3c_config(spec.config)), seen[5]);

  // Interrupted at the probe of k = 6 (the checkpoint after k = 3 holds the selection of
  // k = 1), then started again: the same selection, values and final parameters, and no
  // selection files left beside the removed checkpoint.
  fs::remove(spec.selected_params_path);
  int calls = 0;
  spec.select = [&](std::span<const float>) {
    if (calls == 6) throw std::runtime_error("interrupted");
    return score(calls++);
  };
  EXPECT_THROW(train_run(spec), std::runtime_error);
  ASSERT_TRUE(fs::exists(spec.resume_path));
  calls = 4;  // the resumed run probes from k = 4 on
  spec.select = [&](std::span<const float>) { return score(calls++); };
  const RunResult resumed = train_run(spec);
  EXPECT_TRUE(resumed.resumed);
  EXPECT_EQ(resumed.probe_steps, r.probe_steps);
  EXPECT_EQ(resumed.select_values, r.select_values);
  EXPECT_EQ(resumed.selected_at, r.selected_at);
  EXPECT_EQ(resumed.selected_params, r.selected_params);
  EXPECT_EQ(resumed.params, r.params);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find("resume.ckpt"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

TEST(A3cSelection, AFinishedRunKeptForItsCallerStartsAgainAtItsEnd) {
  // With keep_final_checkpoint a finished run leaves a checkpoint of its end, with the selection
  // of its last probe (made after the last periodic checkpoint). Started again, as after a kill
  // in the caller's evaluation, it neither trains nor probes and gives the same result.
  const auto dir = fs::temp_directory_path() / "shoal_a3c_selection_kept";
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunSpec spec = tiny_spec(dir);
  spec.keep_final_checkpoint = true;
  int calls = 0;
  spec.select = [&](std::span<const float>) { return calls++ == 10 ? 1.0 : 0.5; };
  const RunResult r = train_run(spec);
  ASSERT_EQ(r.probe_steps.size(), 11u);
  EXPECT_EQ(r.selected_at, r.probe_steps.back()) << "the last probe is the best";
  ASSERT_TRUE(fs::exists(spec.resume_path)) << "kept for the caller";

  spec.probe = [](std::span<const float>) -> double { throw std::runtime_error("probed again"); };
  spec.select = spec.probe;
  const RunResult again = train_run(spec);
  EXPECT_TRUE(again.resumed);
  EXPECT_EQ(again.steps, r.steps);
  EXPECT_EQ(again.episodes, r.episodes);
  EXPECT_EQ(again.final_success, r.final_success);
  EXPECT_EQ(again.curve_steps, r.curve_steps);
  EXPECT_EQ(again.curve_success, r.curve_success);
  EXPECT_EQ(again.probe_steps, r.probe_steps);
  EXPECT_EQ(again.probe_values, r.probe_values);
  EXPECT_EQ(again.select_values, r.select_values);
  EXPECT_EQ(again.selected_at, r.selected_at);
  EXPECT_EQ(again.selected_params, r.selected_params);
  EXPECT_EQ(again.params, r.params);

  finish_run(spec, again);
  for (const auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find("resume.ckpt"), std::string::npos) << e.path();
  fs::remove_all(dir);
}

TEST(A3cSelection, ACheckpointWithoutSelectionIsAFileError) {
  const auto dir = fs::temp_directory_path() / "shoal_a3c_selection_old";
  fs::remove_all(dir);
  fs::create_directories(dir);
  RunSpec spec = tiny_spec(dir);
  int calls = 0;
  spec.probe = [&](std::span<const float>) {
    if (++calls == 6) throw std::runtime_error("interrupted");
    return 0.0;
  };
  EXPECT_THROW(train_run(spec), std::runtime_error);
  ASSERT_TRUE(fs::exists(spec.resume_path));
  spec.probe = [](std::span<const float>) { return 0.0; };
  spec.select = [](std::span<const float>) { return 0.5; };
  try {
    train_run(spec);
    ADD_FAILURE() << "a checkpoint without selection resumed into a run with one";
  } catch (const FileError& e) {
    EXPECT_NE(std::string(e.what()).find("without model selection"), std::string::npos) << e.what();
  }
  EXPECT_TRUE(fs::exists(spec.resume_path)) << "the checkpoint is left as it was";
  fs::remove_all(dir);
}

}  // namespace
}  // namespace shoal::a3c
