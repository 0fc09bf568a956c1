#pragma once
// VectorEnv<Env>: binds an env type's per-env kernels to the BatchEnv contract.
//
// An env type is a struct with
//   using Model = ...;   immutable tables built once from the spec
//   using State = ...;   SoA columns of the batch
//   static void reset(const Model&, State&, int64_t i, CounterRng&);    new episode dynamics
//   static void clear_stats(State&, int64_t i);                         zero episode statistics
//   static StepResult step(const Model&, State&, int64_t i, int32_t a, CounterRng&);
//   static const std::byte* observation(const State&);                  (N x obs row) bytes
//   static const int32_t* info(const State&, std::size_t key_index);
// The autoreset bookkeeping below is written once, here, and inlined around those kernels, so a
// step of the whole batch is one loop per chunk with no virtual call per env.

#include <cstring>
#include <utility>

#include "batch_envs/batch_env.h"
#include "kernels/rng.h"

namespace shoal {

template <class Env>
class VectorEnv final : public BatchEnv {
 public:
  using Model = typename Env::Model;
  using State = typename Env::State;

  VectorEnv(EnvSpec spec, int64_t num_envs, AutoresetMode mode, Model model)
      : BatchEnv(std::move(spec), num_envs, mode), model_(std::move(model)), state_(num_envs) {}

  const Model& model() const { return model_; }
  const State& state() const { return state_; }

 protected:
  void reset_range(int64_t begin, int64_t end, const uint8_t* mask) override {
    EpisodeColumns& ep = columns();
    for (int64_t i = begin; i < end; ++i) {
      if (mask != nullptr && mask[i] == 0) continue;
      begin_episode(ep, i);
      ep.reward[i] = 0.0f;
      ep.terminated[i] = 0;
      ep.truncated[i] = 0;
      ep.final_mask[i] = 0;
    }
  }

  void step_range(int64_t begin, int64_t end, const int32_t* actions) override {
    switch (autoreset_mode()) {
      case AutoresetMode::NextStep: step_kernel<AutoresetMode::NextStep>(begin, end, actions); break;
      case AutoresetMode::SameStep: step_kernel<AutoresetMode::SameStep>(begin, end, actions); break;
      case AutoresetMode::Disabled: step_kernel<AutoresetMode::Disabled>(begin, end, actions); break;
    }
  }

  const std::byte* observation_data() const override { return Env::observation(state_); }
  const int32_t* info_data(std::size_t key_index) const override {
    return Env::info(state_, key_index);
  }

 private:
  // Dynamics and statistics of a new episode; the RNG counter is (episode, step 0).
  void begin_episode(EpisodeColumns& ep, int64_t i) {
    CounterRng rng(ep.seed[i], ep.episode[i], 0);
    Env::reset(model_, state_, i, rng);
    Env::clear_stats(state_, i);
    ep.episode_return[i] = 0.0f;
    ep.episode_length[i] = 0;
    ep.pending[i] = kRunning;
  }

  template <AutoresetMode Mode>
  void step_kernel(int64_t begin, int64_t end, const int32_t* actions) {
    EpisodeColumns& ep = columns();
    const int32_t max_steps = spec().max_episode_steps;
    const std::size_t row = spec().observation.row_bytes();
    for (int64_t i = begin; i < end; ++i) {
      // Leftovers of an episode that ended on the previous step.
      if (ep.pending[i] != kRunning) [[unlikely]] {
        if constexpr (Mode == AutoresetMode::NextStep) {
          ++ep.episode[i];
          begin_episode(ep, i);
          ep.reward[i] = 0.0f;
          ep.terminated[i] = 0;
          ep.truncated[i] = 0;
          continue;  // the action is ignored
        } else {
          Env::clear_stats(state_, i);
          ep.episode_return[i] = 0.0f;
          ep.episode_length[i] = 0;
          ep.pending[i] = kRunning;
        }
      }

      // The env's own transition, then the runner's statistics and time limit.
      const int32_t length = ep.episode_length[i] + 1;
      CounterRng rng(ep.seed[i], ep.episode[i], static_cast<uint32_t>(length));
      const StepResult r = Env::step(model_, state_, i, actions[i], rng);
      ep.episode_length[i] = length;
      ep.episode_return[i] += r.reward;
      ep.reward[i] = r.reward;
      const bool truncated = length >= max_steps;
      ep.terminated[i] = r.terminated;
      ep.truncated[i] = truncated;
      if constexpr (Mode == AutoresetMode::SameStep) ep.final_mask[i] = 0;

      // An episode ended: mark it, or (SameStep) reset now and keep the terminal obs.
      if (r.terminated || truncated) [[unlikely]] {
        if constexpr (Mode == AutoresetMode::NextStep) {
          ep.pending[i] = kAutoreset;
        } else if constexpr (Mode == AutoresetMode::SameStep) {
          std::memcpy(final_observation_data() + i * row, Env::observation(state_) + i * row, row);
          ep.final_mask[i] = 1;
          ++ep.episode[i];
          CounterRng reset_rng(ep.seed[i], ep.episode[i], 0);
          Env::reset(model_, state_, i, reset_rng);
          ep.pending[i] = kClearStats;
        } else {
          ep.pending[i] = kFinished;
        }
      }
    }
  }

  Model model_;
  State state_;
};

}  // namespace shoal
