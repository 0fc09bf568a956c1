#pragma once
// The BFS planner of the thesis "Learning Environment Simulators from Sparse
// Signals" (docs/world_model.md): from the encoded observation, expand every action sequence up to
// `depth` steps with the learned transition T (all A^1 + ... + A^depth nodes, one batched
// expansion per depth), score each node with the goal head G against the encoded goal image, and
// return the action path to the best-scoring node anywhere in the tree. The caller runs that path
// once without replanning.

#include <cstdint>
#include <vector>

#include "core/parallel_for.h"
#include "learners/world_model/model.h"
#include "learners/world_model/rollout.h"

namespace shoal::wm {

struct PlanBatch {
  std::int64_t depth = 0;
  std::vector<std::int32_t> actions;  // (B x depth) row-major; -1 after a plan's end
  std::vector<std::int32_t> length;   // (B) depth of the chosen node (1..depth)
  std::vector<float> prob;            // (B) sigmoid(G) of the chosen node
};

class BfsPlanner {
 public:
  // Views `params` (must outlive the planner and stay unchanged). depth in [1, 8].
  BfsPlanner(const WorldModel& model, const float* params, std::int64_t depth = 5);

  std::int64_t depth() const { return depth_; }
  // Nodes searched per plan: A + A^2 + ... + A^depth.
  std::int64_t nodes() const { return nodes_; }

  // Plans for `batch` games from their latents (H x B) and goal latents (H x B). Games are
  // independent, so the result does not depend on `parallel`. Ties go to the shallower node,
  // then to the lower action sequence.
  PlanBatch plan(const float* latents, const float* goal_latents, std::int64_t batch,
                 const ParallelConfig& parallel) const;

  // The logits of G for n latents against one goal's precomputed term (goal_hidden): out[j].
  void goal_logits(const float* latents, std::int64_t n, const float* goal_term, float* out,
                   std::vector<float>& scratch) const;
  // W_goal E(goal) + b of the first layer of G (goal_hidden floats).
  void goal_term(const float* goal_latent, float* out) const;

 private:
  const WorldModel& model_;
  const float* params_;
  std::int64_t depth_, nodes_;
  GruKernel kernel_;
};

}  // namespace shoal::wm
