// A rollout that ends more episodes than the worker has envs grows the worker's observation
// matrix for the terminal observations. The grown columns enter the ICM's padded batch, and the
// weight gradient multiplies them by a zero output gradient, so they must be zeros, never heap
// garbage (0 * NaN = NaN made whole pre-trainings diverge). The heap is first filled with NaN
// bytes and freed, so a grown matrix that is not cleared picks them up.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <vector>

#include "learners/a3c/trainer.h"

namespace shoal::a3c {
namespace {

const std::string kFloor = std::string(SHOAL_TEST_DATA_DIR) + "/kong_floor.csv";

void fill_heap_with_nan() {
  std::vector<void*> blocks;
  for (std::size_t size = 8 << 10; size <= 96 << 10; size += 512) {
    void* p = std::malloc(size);
    std::memset(p, 0xFF, size);  // 0xFFFFFFFF is a float NaN
    blocks.push_back(p);
  }
  for (void* p : blocks) std::free(p);
}

TEST(A3cEpisodeEnds, ManyEpisodeEndsPerRolloutKeepTheParametersFinite) {
  // 3 envs, rollouts of 10 steps and episodes of at most 2 actions: about 15 episode ends per
  // rollout, so the terminal block outgrows the matrix's one spare sub-batch (3 columns) at once;
  // it grows by whole sub-batches, and the columns past the last terminal observation are in the
  // ICM's padded block. The matrix stays below malloc's mmap threshold (fresh mmap pages are
  // zeros), so it comes from the NaN-filled heap.
  const auto cfg = parse_a3c_config(
      a3c_preset("mlp", {{"workers", 1},
                         {"envs_per_worker", 3},
                         {"rollout", 10},
                         {"hidden", 16},
                         {"mlp_hidden", 16},
                         {"icm_hidden", 16},
                         {"log_interval_s", 1e6},
                         {"env", {{"maps", {kFloor}}, {"max_episode_steps", 2}, {"rpp", true}}}}));
  for (int round = 0; round < 3; ++round) {
    fill_heap_with_nan();
    Trainer t(cfg);
    t.train(600);
    EXPECT_GT(t.progress().episodes, t.progress().updates) << "too few episode ends per rollout";
    for (float v : t.params()) ASSERT_TRUE(std::isfinite(v)) << "round " << round;
  }
}

}  // namespace
}  // namespace shoal::a3c
