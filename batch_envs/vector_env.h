#pragma once
// VectorEnv<Env>: binds an env type's per-env kernels to the BatchEnv contract.
//
// An env type is a struct with
//   using Model = ...;   immutable tables built once from the spec
//   using State = ...;   SoA columns of the batch; State(n) or State(n, model)
//   static void reset(const Model&, State&, int64_t i, CounterRng&);    new episode dynamics
//   static void clear_stats(State&, int64_t i);                         zero episode statistics
//   struct Stepper {                                                    a chunk's step
//     Stepper(const Model&, State&);
//     StepResult step(int64_t i, int32_t a, CounterRng&);               touches row i only
//     // optional, for an env whose step does not vectorise as a loop over envs and needs no
//     // RNG: envs [begin, end) at once; steps_before[i] is env i's episode length so far
//     void step_block(int64_t begin, int64_t end, const int32_t* actions,
//                     const int32_t* steps_before, StepResult* out);   out[i - begin]
//   };
//   static const std::byte* observation(const State&);                  (N x obs row) bytes
//   static const int32_t* info(const State&, std::size_t key_index);    (N) int32 statistics
//   template <class F> static void columns(State&, F&& f);  f(name, buffer) for every
//                                                            AlignedBuffer of the state
// and optionally
//   static const std::byte* output(const State&, std::size_t index);  spec().outputs: (N x row)
//   static void after_load(const Model&, State&);  rebuilds what derives from the columns
//   static void probe_cells(const Model&, const State&, int64_t i, CellProbe&);  grid envs
// A Stepper that keeps raw column pointers and has a branch-free step lets the block loop
// below vectorise. The autoreset bookkeeping is written once, here, and inlined around those
// kernels, so a step of the whole batch is one loop per chunk with no virtual call per env.

#include <algorithm>
#include <cstring>
#include <type_traits>
#include <utility>

#include "batch_envs/batch_env.h"
#include "core/rng.h"
#include "core/step_result.h"

namespace shoal {

template <class Env>
class VectorEnv final : public BatchEnv {
 public:
  using Model = typename Env::Model;
  using State = typename Env::State;

  VectorEnv(EnvSpec spec, int64_t num_envs, AutoresetMode mode, Model model)
      : BatchEnv(std::move(spec), num_envs, mode),
        model_(std::move(model)),
        state_(make_state(num_envs, model_)) {}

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
      case AutoresetMode::NextStep:
        step_kernel<AutoresetMode::NextStep>(begin, end, actions);
        break;
      case AutoresetMode::SameStep:
        step_kernel<AutoresetMode::SameStep>(begin, end, actions);
        break;
      case AutoresetMode::Disabled:
        step_kernel<AutoresetMode::Disabled>(begin, end, actions);
        break;
    }
  }

  const std::byte* observation_data() const override { return Env::observation(state_); }
  const int32_t* info_data(std::size_t key_index) const override {
    return Env::info(state_, key_index);
  }
  const std::byte* output_data(std::size_t index) const override {
    if constexpr (requires(const State& s) { Env::output(s, index); })
      return Env::output(state_, index);
    else
      return nullptr;
  }
  void visit_state_columns(const StateColumnVisitor& visit) override {
    Env::columns(state_, [&](const char* name, auto& buffer) {
      visit(name, std::as_writable_bytes(buffer.span()));
    });
  }
  bool probe_cells_into(int64_t i, CellProbe& out) const override {
    if constexpr (requires(CellProbe & p) { Env::probe_cells(model_, state_, i, p); }) {
      Env::probe_cells(model_, state_, i, out);
      return true;
    } else {
      return false;
    }
  }
  void after_load_state() override {
    if constexpr (requires(State & s) { Env::after_load(model_, s); })
      Env::after_load(model_, state_);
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

  // The runner's columns as raw pointers for the block loop (see Env::Stepper).
  struct RawColumns {
    explicit RawColumns(EpisodeColumns& ep)
        : seed(ep.seed.data()),
          episode(ep.episode.data()),
          pending(ep.pending.data()),
          reward(ep.reward.data()),
          terminated(ep.terminated.data()),
          truncated(ep.truncated.data()),
          episode_return(ep.episode_return.data()),
          episode_length(ep.episode_length.data()),
          final_mask(ep.final_mask.data()) {}
    const uint64_t* seed;
    const uint32_t* episode;
    uint8_t* pending;
    float* reward;
    uint8_t* terminated;
    uint8_t* truncated;
    float* episode_return;
    int32_t* episode_length;
    uint8_t* final_mask;
  };

  // The state an env is left in by the step that ends its episode.
  template <AutoresetMode Mode>
  static constexpr uint8_t kEnded = Mode == AutoresetMode::NextStep   ? kAutoreset
                                    : Mode == AutoresetMode::SameStep ? kClearStats
                                                                      : kFinished;

  // One step of envs [begin, end), in blocks. Every env of a block takes the same branch-free
  // step loop, which the compiler vectorises; the rare envs whose episode ended on the previous
  // step are handled around it, one by one:
  //   SameStep: their statistics restart before the loop (they were reset already);
  //   NextStep: the loop steps them like the others, then they are reset, which overwrites
  //             everything that step wrote; so their action is ignored, as the contract says.
  // Env::reset must therefore set the whole dynamic state, and Env::step must be safe (not
  // meaningful) on a terminal state.
  template <AutoresetMode Mode>
  void step_kernel(int64_t begin, int64_t end, const int32_t* actions) {
    constexpr int64_t kBlock = 64;
    EpisodeColumns& ep = columns();
    const typename Env::Stepper stepper(model_, state_);
    const RawColumns c(ep);
    const int32_t max_steps = spec().max_episode_steps;
    uint8_t was_pending[kBlock];
    // An env with its own block step (which needs no RNG) steps the block first; the loop below
    // then only does the runner's bookkeeping.
    constexpr bool kBlockStep = requires(const typename Env::Stepper& st, StepResult* out) {
      st.step_block(int64_t{0}, int64_t{0}, actions, actions, out);
    };
    [[maybe_unused]] StepResult block_results[kBlock];
    for (int64_t b = begin; b < end; b += kBlock) {
      const int64_t e = std::min(end, b + kBlock);
      uint8_t any_pending = 0;
      for (int64_t i = b; i < e; ++i) any_pending |= c.pending[i];
      if (any_pending != 0) {
        if constexpr (Mode == AutoresetMode::SameStep) {
          for (int64_t i = b; i < e; ++i)
            if (c.pending[i] != kRunning) restart_stats(ep, i);
        } else {
          for (int64_t i = b; i < e; ++i) was_pending[i - b] = c.pending[i];
        }
      }

      // The env's own transition, then the runner's statistics and time limit. Env::step
      // touches row i only, so iterations are independent.
      uint8_t any_done = 0;
      if constexpr (kBlockStep) stepper.step_block(b, e, actions, c.episode_length, block_results);
#if !defined(__clang__)  // the sanitizer builds use clang, which has no ivdep
#pragma GCC ivdep
#endif
      for (int64_t i = b; i < e; ++i) {
        const int32_t length = c.episode_length[i] + 1;
        StepResult r;
        if constexpr (kBlockStep) {
          r = block_results[i - b];
        } else {
          CounterRng rng(c.seed[i], c.episode[i], static_cast<uint32_t>(length));
          r = stepper.step(i, actions[i], rng);
        }
        const bool truncated = (length >= max_steps) | r.truncated;
        const bool done = r.terminated | truncated;
        c.episode_length[i] = length;
        c.episode_return[i] += r.reward;
        c.reward[i] = r.reward;
        c.terminated[i] = r.terminated;
        c.truncated[i] = truncated;
        c.pending[i] = done ? kEnded<Mode> : uint8_t{kRunning};
        if constexpr (Mode == AutoresetMode::SameStep) c.final_mask[i] = done;
        any_done |= done;
      }

      if constexpr (Mode == AutoresetMode::NextStep) {
        if (any_pending != 0)
          for (int64_t i = b; i < e; ++i)
            if (was_pending[i - b] != kRunning) autoreset(ep, i);
      }
      if constexpr (Mode == AutoresetMode::SameStep) {
        if (any_done != 0)
          for (int64_t i = b; i < e; ++i)
            if (c.final_mask[i]) end_same_step(ep, i);
      }
    }
  }

  // NextStep: the step after an episode's end resets the env and reports nothing else.
  void autoreset(EpisodeColumns& ep, int64_t i) {
    ++ep.episode[i];
    begin_episode(ep, i);
    ep.reward[i] = 0.0f;
    ep.terminated[i] = 0;
    ep.truncated[i] = 0;
  }

  // SameStep: the first step of an episode that began inside the previous step.
  void restart_stats(EpisodeColumns& ep, int64_t i) {
    Env::clear_stats(state_, i);
    ep.episode_return[i] = 0.0f;
    ep.episode_length[i] = 0;
    ep.pending[i] = kRunning;
  }

  // SameStep end of episode: keep the terminal obs and infos, then reset the dynamics at once.
  // The statistics of the ended episode stay visible until the next step.
  void end_same_step(EpisodeColumns& ep, int64_t i) {
    const std::size_t row = spec().observation.row_bytes();
    std::memcpy(final_observation_data() + i * row, Env::observation(state_) + i * row, row);
    for (std::size_t k = 0; k < spec().info_keys.size(); ++k)
      final_info_data(k)[i] = Env::info(state_, k)[i];
    ++ep.episode[i];
    CounterRng rng(ep.seed[i], ep.episode[i], 0);
    Env::reset(model_, state_, i, rng);
  }

  // A State may size its columns from the model (e.g. an observation row set by the config).
  static State make_state(int64_t n, const Model& m) {
    if constexpr (std::is_constructible_v<State, int64_t, const Model&>)
      return State(n, m);
    else
      return State(n);
  }

  Model model_;
  State state_;
};

}  // namespace shoal
