// The perf gate's fixed-work driver for the learners' hot paths (docs/perf_gate.md), the
// counterpart of gate_step_count for the env kernels:
//   valgrind --tool=callgrind --instr-atstart=no gate_learner_count CASE SIZE STEPS
// sets a case up unmeasured, runs one unmeasured round, then brackets STEPS rounds with
// callgrind's start/stop requests, all on one thread (the A3C worker is the trainer's own
// thread; the gate counts that thread only, see "threads" below). Prints one JSON line: the
// case, its work units, a hash of the results and which threads to count.
//
// Cases (SIZE in brackets):
//   td_modayil   TD(lambda) at Modayil's scale: [P] predictions over 6,000 binary features,
//                458 active, one stream; a round is one update.
//   wm_rollout   the world model's latent rollout kernel: [B] latents x 5 steps per round.
//   wm_plan      depth-5 BFS plans for [G] games per round.
//   a3c_mlp      one A3C + ICM update of the grid MLP, [E] envs x 10-step rollout, one worker.
//   a3c_conv     one A3C + ICM update of the pixel conv net, [E] envs x 5-step rollout.
//
// SHOAL_GATE_INJECT_SLOWDOWN=F (F >= 1) repeats (F - 1) x STEPS extra rounds inside the
// measured region (rounded; so use a STEPS that makes (F - 1) x STEPS whole), so the gate's
// own test can show a slow-down in a learner case failing.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/rng.h"
#include "learners/a3c/a3c_config.h"
#include "learners/a3c/trainer.h"
#include "learners/nexting/td_shared.h"
#include "learners/world_model/model.h"
#include "learners/world_model/planner.h"
#include "learners/world_model/rollout.h"

#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#else
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

namespace {

using shoal::CounterRng;
using shoal::RngStream;

// A case once set up: one round of its work, and a hash of what the rounds computed.
struct GateCase {
  std::function<void()> round;
  std::function<uint64_t()> hash;
  int64_t units_per_round = 1;
  bool worker_threads_only = false;  // count the threads the round starts, not the caller's
};

// FNV-1a over the bits of floats: any changed result changes the hash.
uint64_t hash_floats(const float* v, std::size_t n, uint64_t h = 1469598103934665603ull) {
  for (std::size_t k = 0; k < n; ++k) {
    uint32_t bits;
    std::memcpy(&bits, v + k, sizeof(bits));
    h = (h ^ bits) * 1099511628211ull;
  }
  return h;
}

// Modayil et al.'s scale: P predictions cycling through timescales 0, 0.8, 0.95, 0.9875,
// lambda 0.9, alpha 0.1 / m, on a pool of 64 synthetic frames (bench/nexting_bench.cpp's
// stream: m - 1 random features plus the bias; the cumulant of p is feature p / 4).
GateCase td_modayil(int64_t predictions) {
  constexpr int64_t n = 6000, m = 458;
  constexpr int kFrames = 64;
  shoal::TdConfig c;
  const float timescales[4] = {0.0f, 0.8f, 0.95f, 0.9875f};
  c.gammas.resize(predictions);
  for (int64_t p = 0; p < predictions; ++p) c.gammas[p] = timescales[p % 4];
  c.lambda = 0.9f;
  c.alpha = 0.1f / static_cast<float>(m);
  c.num_features = n;
  c.num_active = m;
  struct State {
    explicit State(const shoal::TdConfig& c) : learner(c, 1) {}
    shoal::TdShared learner;
    std::vector<int32_t> frames;
    std::vector<float> cumulants;
    int t = 0;
  };
  auto s = std::make_shared<State>(c);
  s->frames.resize(kFrames * m);
  s->cumulants.resize(kFrames * predictions);
  std::vector<uint8_t> on(n);
  for (int f = 0; f < kFrames; ++f) {
    std::fill(on.begin(), on.end(), 0);
    CounterRng rng(7, 0, f, RngStream::Bench);
    int32_t* row = s->frames.data() + f * m;
    row[0] = static_cast<int32_t>(n - 1);
    on[n - 1] = 1;
    for (int64_t k = 1; k < m;) {
      const auto j = static_cast<int32_t>(rng.uniform_int(static_cast<uint32_t>(n - 1)));
      if (on[j]) continue;
      on[j] = 1;
      row[k++] = j;
    }
    for (int64_t p = 0; p < predictions; ++p) s->cumulants[f * predictions + p] = on[(p / 4) % n];
  }
  GateCase g;
  g.round = [s, predictions] {
    static const std::vector<shoal::TdTransition> kind{shoal::TdTransition::Continue};
    const int f = s->t % kFrames, h = (s->t + 1) % kFrames;
    s->learner.update(
        {s->frames.data() + f * m, static_cast<std::size_t>(m)},
        {s->cumulants.data() + h * predictions, static_cast<std::size_t>(predictions)},
        {s->frames.data() + h * m, static_cast<std::size_t>(m)}, kind, {1, 0});
    ++s->t;
  };
  g.hash = [s] { return hash_floats(s->learner.weights().data(), s->learner.weights().size()); };
  return g;
}

// The world model with its default shape and seeded parameters, and random latents.
struct WorldModelSetup {
  shoal::wm::WorldModel model{shoal::wm::ModelShape{}};
  shoal::wm::ParamVector params;
  std::vector<float> latents, goals;
  explicit WorldModelSetup(int64_t count) : params(model.num_params()) {
    model.init(params, 7);
    const int64_t h = model.shape().latent;
    latents.resize(h * count);
    goals.resize(h * count);
    CounterRng rng(3, 0, 0, RngStream::Bench);
    for (auto& v : latents) v = rng.uniform_float() * 2 - 1;
    for (auto& v : goals) v = rng.uniform_float() * 2 - 1;
  }
};

GateCase wm_rollout(int64_t batch) {
  constexpr int64_t kSteps = 5;
  struct State {
    explicit State(int64_t b) : w(b) {}
    WorldModelSetup w;
    shoal::wm::GruKernel kernel;
    std::vector<int32_t> actions;
    std::vector<float> out;
  };
  auto s = std::make_shared<State>(batch);
  const int64_t h = s->w.model.shape().latent, na = s->w.model.shape().num_actions;
  s->kernel = shoal::wm::make_gru_kernel(s->w.model.gru(), s->w.params.data());
  CounterRng rng(4, 0, 0, RngStream::Bench);
  for (int64_t k = 0; k < batch * kSteps; ++k)
    s->actions.push_back(static_cast<int32_t>(rng.uniform_int(static_cast<uint32_t>(na))));
  s->out.resize(h * batch * (kSteps + 1));
  GateCase g;
  g.units_per_round = batch * kSteps;
  g.round = [s, batch] {
    shoal::wm::rollout(s->kernel, s->w.latents.data(), batch, s->actions, kSteps, s->out.data(),
                       {1, 0});
  };
  g.hash = [s] { return hash_floats(s->out.data(), s->out.size()); };
  return g;
}

GateCase wm_plan(int64_t games) {
  struct State {
    explicit State(int64_t n) : w(n), planner(w.model, w.params.data(), 5) {}
    WorldModelSetup w;
    shoal::wm::BfsPlanner planner;
    shoal::wm::PlanBatch last;
  };
  auto s = std::make_shared<State>(games);
  GateCase g;
  g.units_per_round = games;
  g.round = [s, games] {
    s->last = s->planner.plan(s->w.latents.data(), s->w.goals.data(), games, {1, 0});
  };
  g.hash = [s] {
    uint64_t h = hash_floats(s->last.prob.data(), s->last.prob.size());
    for (int32_t a : s->last.actions) h = (h ^ static_cast<uint32_t>(a + 1)) * 1099511628211ull;
    return h;
  };
  return g;
}

// One worker's update is a round: train() to the next multiple of envs x rollout agent steps.
// The trainer's own thread runs it; the calling thread only waits (its polling loop depends on
// wall time), so the gate counts the worker threads.
GateCase a3c_update(const std::string& network, int64_t envs) {
  const bool conv = network == "conv";
  const int64_t rollout = conv ? 5 : 10;
  nlohmann::json overrides = {{"workers", 1},       {"envs_per_worker", envs},
                              {"rollout", rollout}, {"log_interval_s", 1e6},
                              {"seed", 5},          {"cut_at_episode_end", false}};
  struct State {
    explicit State(const shoal::a3c::A3cConfig& c) : trainer(c) {}
    shoal::a3c::Trainer trainer;
    int64_t target = 0;
  };
  auto s = std::make_shared<State>(
      shoal::a3c::parse_a3c_config(shoal::a3c::a3c_preset(network, overrides)));
  GateCase g;
  g.units_per_round = envs * rollout;
  g.worker_threads_only = true;
  g.round = [s, per = envs * rollout] {
    s->target += per;
    s->trainer.train(s->target);
  };
  g.hash = [s] { return hash_floats(s->trainer.params().data(), s->trainer.params().size()); };
  return g;
}

GateCase make_case(const std::string& name, int64_t size) {
  if (name == "td_modayil") return td_modayil(size);
  if (name == "wm_rollout") return wm_rollout(size);
  if (name == "wm_plan") return wm_plan(size);
  if (name == "a3c_mlp") return a3c_update("mlp", size);
  if (name == "a3c_conv") return a3c_update("conv", size);
  std::fprintf(stderr,
               "unknown case '%s': expected td_modayil, wm_rollout, wm_plan, a3c_mlp or a3c_conv\n",
               name.c_str());
  std::exit(2);
}

int64_t injected_rounds(int steps) {
  const char* env = std::getenv("SHOAL_GATE_INJECT_SLOWDOWN");
  if (env == nullptr || *env == '\0') return 0;
  const double f = std::atof(env);
  if (!(f >= 1.0) || f > 10.0) {
    std::fprintf(stderr, "SHOAL_GATE_INJECT_SLOWDOWN=%s: expected a factor in [1, 10]\n", env);
    std::exit(2);
  }
  return std::llround((f - 1.0) * steps);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 4) {
    std::fprintf(stderr, "usage: %s CASE SIZE STEPS\n", argv[0]);
    return 2;
  }
  const std::string name = argv[1];
  const int64_t size = std::atoll(argv[2]);
  const int steps = std::atoi(argv[3]);
  if (size < 1 || steps < 1) {
    std::fprintf(stderr, "SIZE = %s and STEPS = %s: expected positive integers\n", argv[2],
                 argv[3]);
    return 2;
  }
  GateCase c = make_case(name, size);
  const int64_t extra = injected_rounds(steps);
  // One unmeasured round first, so that first-call effects (buffers grown, an env's first
  // reset) stay outside the count.
  c.round();
  CALLGRIND_START_INSTRUMENTATION;
  for (int64_t t = 0; t < steps + extra; ++t) c.round();
  CALLGRIND_STOP_INSTRUMENTATION;
  char hash[32];
  std::snprintf(hash, sizeof(hash), "%016llx", static_cast<unsigned long long>(c.hash()));
  const nlohmann::json out = {{"case", name},
                              {"size", size},
                              {"steps", steps},
                              {"extra_rounds", extra},
                              {"units", c.units_per_round * steps},
                              {"threads", c.worker_threads_only ? "workers" : "all"},
                              {"hash", hash}};
  std::printf("%s\n", out.dump().c_str());
  return 0;
}
