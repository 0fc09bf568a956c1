#include "learners/world_model/cluster.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <string>

#include "core/error.h"
#include "core/rng.h"

namespace shoal::wm {
namespace {

// Squared distance in 16 fixed partial sums (vectorisable, the same for every call order),
// widened to double at the end.
double sq_dist(const float* a, const float* b, std::int64_t d) {
  constexpr int kLanes = 16;
  float acc[kLanes] = {};
  std::int64_t i = 0;
  for (; i + kLanes <= d; i += kLanes)
    for (int l = 0; l < kLanes; ++l) {
      const float t = a[i + l] - b[i + l];
      acc[l] = std::fma(t, t, acc[l]);
    }
  double s = 0;
  for (; i < d; ++i) s += static_cast<double>(a[i] - b[i]) * (a[i] - b[i]);
  for (int l = 0; l < kLanes; ++l) s += acc[l];
  return s;
}

// k-means++ seeding into r.centers: the first center uniformly, each next one with probability
// proportional to the squared distance to the nearest center chosen so far.
void seed_centers(const float* x, std::int64_t d, std::int64_t n, std::int64_t k, CounterRng& rng,
                  KMeansResult& r) {
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  std::int64_t pick = rng.uniform_int(static_cast<std::uint32_t>(n));
  for (std::int64_t j = 0; j < k; ++j) {
    std::copy(x + pick * d, x + (pick + 1) * d, r.centers.begin() + j * d);
    double total = 0;
    for (std::int64_t i = 0; i < n; ++i) {
      nearest[i] = std::min(nearest[i], sq_dist(x + i * d, r.centers.data() + j * d, d));
      total += nearest[i];
    }
    if (j + 1 == k) break;
    if (total <= 0) {  // fewer distinct points than clusters: any point will do
      pick = rng.uniform_int(static_cast<std::uint32_t>(n));
      continue;
    }
    const double target = static_cast<double>(rng.uniform_float()) * total;
    double acc = 0;
    pick = n - 1;
    for (std::int64_t i = 0; i < n; ++i) {
      acc += nearest[i];
      if (acc > target) {
        pick = i;
        break;
      }
    }
  }
}

// Lloyd's assignment step: each point's nearest center into r.labels, its squared distance
// into dist. Returns whether any label changed.
bool assign_labels(const float* x, std::int64_t d, std::int64_t n, std::int64_t k, KMeansResult& r,
                   std::vector<double>& dist) {
  bool changed = false;
  for (std::int64_t i = 0; i < n; ++i) {
    double best = std::numeric_limits<double>::infinity();
    std::int32_t arg = 0;
    for (std::int64_t j = 0; j < k; ++j) {
      const double s = sq_dist(x + i * d, r.centers.data() + j * d, d);
      if (s < best) {
        best = s;
        arg = static_cast<std::int32_t>(j);
      }
    }
    dist[i] = best;
    if (r.labels[i] != arg) changed = true;
    r.labels[i] = arg;
  }
  return changed;
}

// Lloyd's update step: each center the mean of its points; an empty cluster is re-seeded at the
// point farthest from its center.
void update_centers(const float* x, std::int64_t d, std::int64_t n, std::int64_t k, KMeansResult& r,
                    std::vector<double>& dist, std::vector<double>& sums,
                    std::vector<std::int64_t>& counts) {
  std::fill(sums.begin(), sums.end(), 0.0);
  std::fill(counts.begin(), counts.end(), 0);
  for (std::int64_t i = 0; i < n; ++i) {
    ++counts[r.labels[i]];
    for (std::int64_t q = 0; q < d; ++q) sums[r.labels[i] * d + q] += x[i * d + q];
  }
  for (std::int64_t j = 0; j < k; ++j) {
    if (counts[j] == 0) {
      const auto far = std::max_element(dist.begin(), dist.end()) - dist.begin();
      std::copy(x + far * d, x + (far + 1) * d, r.centers.begin() + j * d);
      dist[far] = 0;
      continue;
    }
    for (std::int64_t q = 0; q < d; ++q)
      r.centers[j * d + q] = static_cast<float>(sums[j * d + q] / counts[j]);
  }
}

// One k-means++ + Lloyd run. Distances in double so that assignments do not hinge on rounding.
KMeansResult run_once(const float* x, std::int64_t d, std::int64_t n, const KMeansConfig& c,
                      std::uint32_t restart) {
  const std::int64_t k = c.clusters;
  KMeansResult r;
  r.centers.assign(d * k, 0.0f);
  r.labels.assign(n, -1);
  CounterRng rng(c.seed, restart, 0, RngStream::Policy);
  seed_centers(x, d, n, k, rng, r);
  // Lloyd iterations until no label changes.
  std::vector<double> sums(d * k);
  std::vector<std::int64_t> counts(k);
  std::vector<double> dist(n);
  for (r.iterations = 0; r.iterations < c.max_iterations; ++r.iterations) {
    if (!assign_labels(x, d, n, k, r, dist)) break;
    update_centers(x, d, n, k, r, dist, sums, counts);
  }
  r.inertia = 0;
  for (std::int64_t i = 0; i < n; ++i)
    r.inertia += sq_dist(x + i * d, r.centers.data() + r.labels[i] * d, d);
  return r;
}

}  // namespace

KMeansResult kmeans(std::span<const float> points, std::int64_t d, std::int64_t n,
                    const KMeansConfig& c, const ParallelConfig& parallel) {
  if (d <= 0 || n <= 0 || c.clusters <= 0 || c.restarts <= 0 || c.max_iterations <= 0)
    throw InvalidArgument("kmeans: dimension " + std::to_string(d) + ", points " +
                          std::to_string(n) + ", clusters " + std::to_string(c.clusters) +
                          ", restarts " + std::to_string(c.restarts) + " and max_iterations " +
                          std::to_string(c.max_iterations) + " must all be positive");
  if (n < c.clusters)
    throw InvalidArgument("kmeans: " + std::to_string(n) + " points for " +
                          std::to_string(c.clusters) + " clusters");
  if (static_cast<std::int64_t>(points.size()) != d * n)
    throw InvalidArgument("kmeans: " + std::to_string(points.size()) +
                          " values given, expected d * n = " + std::to_string(d * n));
  std::vector<KMeansResult> runs(c.restarts);
  parallel_for(c.restarts, {parallel.threads, 1}, [&](std::int64_t begin, std::int64_t end) {
    for (std::int64_t i = begin; i < end; ++i)
      runs[i] = run_once(points.data(), d, n, c, static_cast<std::uint32_t>(i));
  });
  std::int64_t best = 0;
  for (std::int64_t i = 1; i < c.restarts; ++i)
    if (runs[i].inertia < runs[best].inertia) best = i;
  return std::move(runs[best]);
}

double normalized_mutual_information(std::span<const std::int32_t> u,
                                     std::span<const std::int32_t> v, NmiNorm norm) {
  if (u.size() != v.size() || u.empty())
    throw InvalidArgument("normalized_mutual_information: labelings of " +
                          std::to_string(u.size()) + " and " + std::to_string(v.size()) +
                          " points; expected equal, non-zero lengths");
  std::map<std::int32_t, double> pu, pv;
  std::map<std::pair<std::int32_t, std::int32_t>, double> joint;
  const double w = 1.0 / static_cast<double>(u.size());
  for (std::size_t i = 0; i < u.size(); ++i) {
    if (u[i] < 0 || v[i] < 0)
      throw InvalidArgument("normalized_mutual_information: negative label " +
                            std::to_string(std::min(u[i], v[i])) + " at index " +
                            std::to_string(i));
    pu[u[i]] += w;
    pv[v[i]] += w;
    joint[{u[i], v[i]}] += w;
  }
  const auto entropy = [](const std::map<std::int32_t, double>& p) {
    double h = 0;
    for (const auto& [k, q] : p) h -= q * std::log(q);
    return h;
  };
  const double hu = entropy(pu), hv = entropy(pv);
  if (pu.size() == 1 && pv.size() == 1) return 1.0;
  if (pu.size() == 1 || pv.size() == 1) return 0.0;
  double mi = 0;
  for (const auto& [key, q] : joint) mi += q * std::log(q / (pu[key.first] * pv[key.second]));
  const double denom = norm == NmiNorm::Geometric ? std::sqrt(hu * hv) : 0.5 * (hu + hv);
  return std::clamp(mi / denom, 0.0, 1.0);
}

}  // namespace shoal::wm
