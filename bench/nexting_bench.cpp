#include "bench/nexting_bench.h"

#include <algorithm>
#include <chrono>
#include <vector>

#include "bench/throughput.h"
#include "core/rng.h"
#include "learners/nexting/fish_experiment.h"
#include "learners/nexting/td_shared.h"

namespace shoal {
namespace {

using Clock = std::chrono::steady_clock;

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// Runs body() repeatedly for about `seconds`; returns calls per second.
template <class Body>
double rate(double seconds, Body&& body) {
  const auto t0 = Clock::now();
  int64_t calls = 0;
  double elapsed = 0;
  do {
    body();
    ++calls;
    elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  } while (elapsed < seconds);
  return static_cast<double>(calls) / elapsed;
}

}  // namespace

double bench_fish_learning(const FishLearningBench& o) {
  // Nexting fish that never stop learning: the six seed timescales on the guppy maze.
  FishSchool::Options s;
  s.td = seed_fish_methods()[0].td;
  s.num_fish = o.num_fish;
  s.seed = 12345;
  s.trials = 0;  // endless
  s.parallel = {o.threads, 0};
  FishSchool school(s);
  for (int i = 0; i < 20; ++i) school.step();
  std::vector<double> r;
  for (int k = 0; k < o.repetitions; ++k)
    r.push_back(rate(o.seconds, [&] { school.step(); }) * static_cast<double>(o.num_fish));
  return median(r);
}

ModayilResult bench_modayil(const ModayilBench& o) {
  TdConfig c;
  const float timescales[4] = {0.0f, 0.8f, 0.95f, 0.9875f};
  c.gammas.resize(o.num_predictions);
  for (int64_t p = 0; p < o.num_predictions; ++p) c.gammas[p] = timescales[p % 4];
  c.lambda = 0.9f;
  c.alpha = 0.1f / static_cast<float>(o.num_active);
  c.num_features = o.num_features;
  c.num_active = o.num_active;
  TdShared learner(c, 1);

  // A pool of synthetic sensor frames: m - 1 distinct random features plus the bias (the
  // last index); the cumulant of prediction p is whether feature p / 4 is on.
  constexpr int kFrames = 64;
  const int64_t n = o.num_features, m = o.num_active, P = o.num_predictions;
  std::vector<int32_t> frames(kFrames * m);
  std::vector<float> cumulants(kFrames * P);
  std::vector<uint8_t> on(n);
  for (int f = 0; f < kFrames; ++f) {
    std::fill(on.begin(), on.end(), 0);
    CounterRng rng(7, 0, f, RngStream::Bench);
    int32_t* row = frames.data() + f * m;
    row[0] = static_cast<int32_t>(n - 1);
    on[n - 1] = 1;
    for (int64_t k = 1; k < m;) {
      const auto j = static_cast<int32_t>(rng.uniform_int(static_cast<uint32_t>(n - 1)));
      if (on[j]) continue;
      on[j] = 1;
      row[k++] = j;
    }
    for (int64_t p = 0; p < P; ++p) cumulants[f * P + p] = on[(p / 4) % n];
  }

  // Timed updates along the stream, frame t -> t + 1.
  const std::vector<TdTransition> kind{TdTransition::Continue};
  const ParallelConfig parallel{o.threads, 0};
  int t = 0;
  auto update = [&] {
    const int f = t % kFrames, g = (t + 1) % kFrames;
    learner.update({frames.data() + f * m, static_cast<std::size_t>(m)},
                   {cumulants.data() + g * P, static_cast<std::size_t>(P)},
                   {frames.data() + g * m, static_cast<std::size_t>(m)}, kind, parallel);
    ++t;
  };
  for (int i = 0; i < 3; ++i) update();
  std::vector<double> r;
  for (int k = 0; k < o.repetitions; ++k) r.push_back(rate(o.seconds, update));

  ModayilResult out;
  out.updates_per_s = median(r);
  out.bytes_per_update = learner.bytes_per_update();
  out.membw_gbs = measure_copy_bandwidth_gbs(o.threads);
  out.bw_fraction = out.updates_per_s * out.bytes_per_update / (out.membw_gbs * 1e9);
  return out;
}

}  // namespace shoal
