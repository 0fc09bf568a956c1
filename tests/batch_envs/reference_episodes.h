#pragma once
// The autoreset bookkeeping of a plain one-env reference, spelled out once for the fish maze and
// MNIST references (docs/engine.md's engine contract, Autoreset and Seeding): the env's seed and episode
// counter, the last step's reward and flags, the episode's return and length, and when a new
// episode begins in each mode. The env part supplies
//   void start_episode(CounterRng& rng);   // its state at (seed, episode, step 0)
//   void clear_stats();                    // its own episode statistics
//   Move move(int action, CounterRng& rng); // one step, rng at (seed, episode, step number)
//   void keep_final();                     // SameStep: save what the final observation shows

#include <cstdint>

#include "batch_envs/autoreset.h"
#include "core/rng.h"

namespace shoal::testing {

struct Move {
  float reward = 0;
  bool terminated = false;
};

class ReferenceEpisodes {
 public:
  ReferenceEpisodes(int32_t max_episode_steps, AutoresetMode mode)
      : max_steps_(max_episode_steps), mode_(mode) {}

  template <class Env>
  void reset(Env& env, uint64_t seed) {
    seed_ = seed;
    episode_ = 0;
    begin(env);
  }

  // reset(mask) of this env: its next episode begins now.
  template <class Env>
  void reset_next_episode(Env& env) {
    ++episode_;
    begin(env);
  }

  template <class Env>
  void step(Env& env, int action) {
    has_final_ = false;
    if (ended_last_step_) {
      ended_last_step_ = false;
      if (mode_ == AutoresetMode::NextStep) {
        // The step after an end only resets; the action is ignored.
        ++episode_;
        start(env);
        clear_stats(env);
        reward_ = 0;
        terminated_ = truncated_ = false;
        return;
      }
      // SameStep: the reset happened already; statistics restart now.
      clear_stats(env);
    }
    ++length_;
    CounterRng rng(seed_, episode_, static_cast<uint32_t>(length_));
    const Move m = env.move(action, rng);
    reward_ = m.reward;
    return_ += reward_;
    terminated_ = m.terminated;
    truncated_ = length_ >= max_steps_;
    if (terminated_ || truncated_) {
      ended_last_step_ = true;
      if (mode_ == AutoresetMode::SameStep) {
        // New episode now; the ended episode's statistics stay visible this step.
        has_final_ = true;
        env.keep_final();
        ++episode_;
        start(env);
      }
    }
  }

  float reward() const { return reward_; }
  bool terminated() const { return terminated_; }
  bool truncated() const { return truncated_; }
  float episode_return() const { return return_; }
  int32_t episode_length() const { return length_; }
  bool has_final() const { return has_final_; }

 private:
  template <class Env>
  void start(Env& env) {
    CounterRng rng(seed_, episode_, 0);
    env.start_episode(rng);
  }
  template <class Env>
  void clear_stats(Env& env) {
    return_ = 0;
    length_ = 0;
    env.clear_stats();
  }
  template <class Env>
  void begin(Env& env) {
    start(env);
    clear_stats(env);
    reward_ = 0;
    terminated_ = truncated_ = ended_last_step_ = has_final_ = false;
  }

  int32_t max_steps_;
  AutoresetMode mode_;
  uint64_t seed_ = 0;
  uint32_t episode_ = 0;
  float reward_ = 0, return_ = 0;
  int32_t length_ = 0;
  bool terminated_ = false, truncated_ = false;
  bool ended_last_step_ = false;
  bool has_final_ = false;
};

}  // namespace shoal::testing
