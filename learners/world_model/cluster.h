#pragma once
// k-means++ and normalized mutual information, for the NMI evaluation of docs/world_model.md:
// cluster latents into k groups and measure how much the clusters tell about the true digit.

#include <cstdint>
#include <span>
#include <vector>

#include "core/parallel_for.h"

namespace shoal::wm {

struct KMeansConfig {
  std::int64_t clusters = 10;
  std::int64_t restarts = 100;
  std::int64_t max_iterations = 300;
  std::uint64_t seed = 1;
};

struct KMeansResult {
  std::vector<std::int32_t> labels;  // (n) cluster of each point
  std::vector<float> centers;        // (d x clusters) column-major
  double inertia = 0;                // sum of squared distances to the assigned centers
  std::int64_t iterations = 0;       // of the kept restart
};

// Lloyd's algorithm from k-means++ seeds (D^2 sampling), `restarts` times; keeps the restart of
// lowest inertia (the first on a tie). points is (d x n) column-major. Each restart draws from
// its own CounterRng(seed, restart, ...), and restarts run in parallel, so the result does not
// depend on `parallel`. An empty cluster is re-seeded with the point farthest from its center.
// InvalidArgument when n < clusters or a size is not positive.
KMeansResult kmeans(std::span<const float> points, std::int64_t d, std::int64_t n,
                    const KMeansConfig& config, const ParallelConfig& parallel = {});

enum class NmiNorm { Geometric, Arithmetic };

// NMI(U, V) = I(U; V) / norm(H(U), H(V)) with norm sqrt(H(U) H(V)) (geometric) or
// (H(U) + H(V)) / 2 (arithmetic), natural logs. Labels are any non-negative ints. When both
// labelings are constant the NMI is 1; when only one is, 0 (as scikit-learn). InvalidArgument
// for different lengths, empty input or a negative label.
double normalized_mutual_information(std::span<const std::int32_t> u,
                                     std::span<const std::int32_t> v,
                                     NmiNorm norm = NmiNorm::Geometric);

}  // namespace shoal::wm
