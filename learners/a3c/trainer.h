#pragma once
// Asynchronous A3C (+ ICM) training: `workers` std::threads, each owning a sub-batch of
// `envs_per_worker` envs, its own copy of the network and its own Adam. A worker acts on its
// sub-batch with batched inference for up to `rollout` steps (fewer when cut_at_episode_end
// ends the rollout with the episode), computes the gradient of the A3C and predictor losses
// locally, scales and clips it (scale_and_clip), and applies it to the shared parameters with
// nn::Adam::step_shared (relaxed atomic_ref element updates, Hogwild style: no lock, no data
// race), then reloads them with nn::load_shared.

#include <atomic>
#include <cstdint>
#include <deque>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/aligned_buffer.h"
#include "learners/a3c/a3c_config.h"
#include "learners/a3c/model.h"

namespace shoal::a3c {

// Progress counters, summed over all workers.
struct TrainProgress {
  std::int64_t steps = 0;      // agent steps (each `action_repeat` frames)
  std::int64_t episodes = 0;   // completed episodes
  std::int64_t successes = 0;  // of them, won (terminated with a positive reward)
  std::int64_t updates = 0;
  double running_success = 0;      // over the last success_window episodes
  std::int64_t window_fill = 0;    // episodes in that window
  std::int64_t converged_at = -1;  // steps when the full window first reached the threshold
  // Means since the previous snapshot (of updates / episodes in that interval).
  double mean_return = 0, policy_loss = 0, value_loss = 0, entropy = 0, inverse_loss = 0,
         forward_loss = 0, intrinsic = 0, grad_norm = 0;
  // Gradient norms before clipping (after loss_scale): the policy's (or, with joint clipping,
  // the whole gradient's) and the ICM's (0 with joint clipping).
  double icm_grad_norm = 0;
  double steps_per_s = 0;
  double elapsed_s = 0;
};

class Trainer {
 public:
  explicit Trainer(const A3cConfig& cfg);
  ~Trainer();

  const A3cConfig& config() const { return cfg_; }
  A3cModel& model() { return *model_; }
  // The shared parameters (read them only while no training runs).
  std::span<const float> params() const { return shared_.span(); }
  void set_params(std::span<const float> params);

  // Runs the workers until `max_steps` agent steps in all (counting earlier calls), or until
  // convergence (success >= `stop_success` over the full window) when stop_success <= 1: the
  // workers stop after the update in which the window first reached it, so with one worker
  // the parameters at the stop are a function of the seed too. `log` (may be empty) receives a
  // snapshot every log_interval_s and at the end; `progress` prints a one-line display on
  // stderr. Calling train(a) then train(b) runs the same updates as train(b) alone (with one
  // worker, bit for bit): chunks are how callers sample curves and checkpoint on the way.
  void train(std::int64_t max_steps, double stop_success = 2.0,
             const std::function<void(const TrainProgress&)>& log = {}, bool progress = false);
  TrainProgress progress() const;

  // Checkpoint: parameters, every worker's Adam moments and step count, the counters, the
  // running-success window, every worker's batch of envs as data (BatchEnv::save_state), the
  // LSTM states and the config, plus `extra` (the caller's own JSON, returned by load). load()
  // needs the same network, number of workers, envs per worker and env config (FileError
  // otherwise, before anything changes). A checkpoint without env states (written before
  // batches could save them) still loads: its envs restart with fresh seeds.
  void save(const std::string& path, const nlohmann::json& extra = nlohmann::json::object()) const;
  nlohmann::json load(const std::string& path);

  // Convergence threshold tracked by progress().converged_at (default 0.8).
  void set_success_threshold(double t) { threshold_ = t; }

  struct Worker;

 private:
  friend struct Worker;
  void record_episode(bool success);
  nlohmann::json window_json() const;
  void restore_counters(const nlohmann::json& meta);
  A3cConfig cfg_;
  std::unique_ptr<A3cModel> model_;  // layout and metadata; workers own their own copies
  // The parameter arrays (shared, and each worker's copy and gradient) start on a cache line:
  // the layout's tensor offsets are multiples of 16 floats, so every tensor view is 64-byte
  // aligned and Eigen takes the same code paths (and roundings: packet FMAs vs scalar peels) for
  // every array. With std::vector the alignment, and the last bits of some products, would vary
  // between allocations, and one worker's run would not be a function of its seed.
  AlignedBuffer<float> shared_;
  std::vector<std::unique_ptr<Worker>> workers_;
  std::atomic<std::int64_t> steps_{0};
  std::atomic<bool> stop_{false};
  bool stop_at_convergence_ = false;  // set by train(); read under mutex_
  double threshold_ = 0.8;
  double elapsed_s_ = 0;

  // Statistics (a mutex for the bookkeeping only; the parameters never take a lock).
  mutable std::mutex mutex_;
  std::int64_t episodes_ = 0, successes_ = 0, updates_ = 0, converged_at_ = -1;
  std::deque<std::uint8_t> window_;
  std::int64_t window_sum_ = 0;
  struct Interval {
    double returns = 0, episodes = 0, policy = 0, value = 0, entropy = 0, inverse = 0, forward = 0,
           intrinsic = 0, grad_norm = 0, icm_grad_norm = 0, updates = 0;
  } interval_;
};

// A JSONL line of a snapshot.
nlohmann::json to_json(const TrainProgress& p);

}  // namespace shoal::a3c
