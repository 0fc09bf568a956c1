#include "sweep/rollout_runner.h"

#include <chrono>
#include <limits>

#include "batch_envs/config.h"
#include "batch_envs/registry.h"
#include "core/aligned_buffer.h"
#include "core/parallel_for.h"
#include "core/rng.h"

namespace shoal::sweep {
namespace {

RunOutput run_rollout(const nlohmann::json& p, uint64_t seed, const RunContext& ctx) {
  const char* kind = "rollout";
  MakeOptions make;
  make.num_envs = config_int(kind, p, "num_envs", 1, int64_t{1} << 24);
  make.config = p.at("config");
  make.parallel = {ctx.threads, 0};
  const int64_t steps = config_int(kind, p, "steps", 1, std::numeric_limits<int32_t>::max());
  auto env = make_env(config_string(kind, p, "env"), make);

  const uint64_t base = mix_seed(seed);
  env->reset(base);
  const auto num_actions = static_cast<uint32_t>(env->spec().num_actions);
  const int64_t n = env->num_envs();
  AlignedBuffer<int32_t> actions(n);

  // Sums over ended episodes in env order, so they do not depend on the thread count.
  double return_sum = 0, length_sum = 0;
  int64_t episodes = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (int64_t t = 0; t < steps; ++t) {
    // Action of env i at step t: a pure function of (seed, i, t), on the policy stream.
    parallel_for(n, make.parallel, [&](int64_t b, int64_t e) {
      for (int64_t i = b; i < e; ++i) {
        CounterRng rng(base, static_cast<uint32_t>(i), static_cast<uint32_t>(t), RngStream::Policy);
        actions[i] = static_cast<int32_t>(rng.uniform_int(num_actions));
      }
    });
    env->step(actions.span());
    const auto term = env->terminated(), trunc = env->truncated();
    const auto ret = env->episode_return();
    const auto len = env->episode_length();
    for (int64_t i = 0; i < n; ++i)
      if (term[i] | trunc[i]) {
        return_sum += ret[i];
        length_sum += len[i];
        ++episodes;
      }
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  RunOutput out;
  out.metrics["episodes"] = episodes;
  out.metrics["env_steps"] = n * steps;
  out.metrics["mean_return"] = episodes ? return_sum / episodes : 0.0;
  out.metrics["mean_length"] = episodes ? length_sum / episodes : 0.0;
  out.timing["steps_per_s"] = seconds > 0 ? static_cast<double>(n * steps) / seconds : 0.0;
  return out;
}

}  // namespace

RunnerKind rollout_runner() {
  return {"a registered env stepped by a seeded uniform random policy",
          {{"env", "FishMaze-v0"},
           {"num_envs", 256},
           {"steps", 1000},
           {"config", nlohmann::json::object()}},
          run_rollout};
}

}  // namespace shoal::sweep
