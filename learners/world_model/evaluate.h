#pragma once
// Evaluations of a trained world model (docs/world_model.md): BFS-planner success in the real game,
// and the NMI between k-means clusters of simulated latents and the true digits at each simulated
// step.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "core/parallel_for.h"
#include "learners/world_model/cluster.h"
#include "learners/world_model/games.h"
#include "learners/world_model/model.h"

namespace shoal::wm {

struct PlannerEval {
  std::int64_t games = 0, successes = 0;
  double success_rate() const { return games ? static_cast<double>(successes) / games : 0.0; }
  double mean_plan_length = 0;
  double seconds_planning = 0;  // wall time of the plan() call alone
  // Games and successes by their start's shortest distance to the goal in the game's actions:
  // index d for d steps (1-9), index 0 for a start that cannot reach the goal at all.
  std::vector<std::int64_t> games_at_distance, successes_at_distance;
};

// (distance, games, successes) for every distance some game started at, nearest first: the rows
// that records and eval.json keep as "by_distance".
std::vector<std::array<std::int64_t, 3>> success_by_distance(const PlannerEval& e);

// The fewest actions that take digit `from` to digit `to` in the game of `source` (a breadth-first
// search over the ten digits), or 0 when no sequence of actions does.
std::int32_t shortest_distance(const GameSource& source, std::int32_t from, std::int32_t to);

// `games` fresh games (env seeds first_seed + i): encode o_0 and the goal image, plan once with
// the depth-`depth` BFS planner, run the plan in the engine without replanning; a success is a
// game that reaches its goal within the plan.
PlannerEval evaluate_planner(const WorldModel& model, const float* params, GameSource& source,
                             std::int64_t games, std::uint64_t first_seed, std::int64_t depth,
                             const ParallelConfig& parallel);

struct NmiEval {
  std::vector<double> nmi;  // (steps + 1) NMI at simulated step 0..steps
  std::int64_t sequences = 0, latent = 0;
  // Latents (latent x sequences) and true digits for steps 0..3 (fewer if steps < 3), for PCA.
  std::vector<std::vector<float>> latents;
  std::vector<std::vector<std::int32_t>> digits;
};

// `sequences` start images (uniform over the pool, so over all ten digits) and uniformly random
// action sequences of `steps`; the latents E(o_0) are rolled forward with T, and at each step the
// latents are clustered (k-means++, `kmeans` settings, k = 10) and compared with the true digits.
NmiEval evaluate_nmi(const WorldModel& model, const float* params, const GameSource& source,
                     std::int64_t sequences, std::int64_t steps, const KMeansConfig& kmeans,
                     NmiNorm norm, std::uint64_t seed, const ParallelConfig& parallel);

// The whole evaluation of a trained model, as `shoal worldmodel eval` and the `worldmodel` sweep
// kind both run it: the planner on `games` fresh games, then, with nmi_sequences > 0, the NMI per
// simulated step. Evaluation seed s plays the games with env seeds kEvalGameSeed + s + i, far
// from any training game's seed.
inline constexpr std::uint64_t kEvalGameSeed = 2'000'000'000ull;
struct ModelEvalOptions {
  std::int64_t games = 500, depth = 5;
  std::uint64_t seed = 0;  // the planner's games (above)
  std::int64_t nmi_sequences = 0, nmi_steps = 20;
  KMeansConfig kmeans;
  NmiNorm norm = NmiNorm::Geometric;
  std::uint64_t nmi_seed = 0;  // the NMI's start images and action sequences
  ParallelConfig parallel;
};
struct ModelEval {
  PlannerEval planner;
  std::optional<NmiEval> nmi;
  double seconds = 0;  // wall time of the whole evaluation
};
ModelEval evaluate_model(const WorldModel& model, const float* params, GameSource& source,
                         const ModelEvalOptions& options);

// The thesis's PCA figure: latents of steps 0..3 projected on the top 3 principal components of
// the step-0 latents, drawn as four panels (an oblique 3-D view), points coloured by true digit.
void write_pca_png(const std::string& path, const NmiEval& eval);

}  // namespace shoal::wm
