#pragma once
// The vector-env interface: a batch of N envs of one type stepped together.
//
// This class owns the contract that is the same for every env type (docs/engine.md, "The engine
// contract"): seeding, the autoreset modes, time limits, episode statistics and the validation
// of every call. Env types plug in through VectorEnv<Env> (vector_env.h), which fuses their
// per-env kernels into one loop.
//
// Thread-safety: one BatchEnv is driven by one caller thread; it parallelises internally.
// Output spans stay valid for the env's lifetime and are overwritten by the next call.

#include <cstddef>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "batch_envs/autoreset.h"
#include "batch_envs/env_spec.h"
#include "core/adaptive_threads.h"
#include "core/aligned_buffer.h"
#include "core/parallel_for.h"

namespace shoal {

// Per-env bookkeeping of the runner, one column each.
enum PendingState : uint8_t {
  kRunning = 0,     // the env is mid-episode
  kAutoreset = 1,   // NextStep: the last step ended an episode; the next step resets it
  kClearStats = 2,  // SameStep: already reset; the next step starts new episode statistics
  kFinished = 3,    // Disabled: ended; only reset() may touch it
};

// The columns, each declared once and expanded into EpisodeColumns.
#define SHOAL_EPISODE_COLUMNS(X)                                                    \
  X(uint64_t, seed)          /* the env's own seed */                               \
  X(uint32_t, episode)       /* episodes begun since reset(seed); RNG counter */    \
  X(uint8_t, pending)        /* PendingState */                                     \
  X(float, reward)           /* reward of the last step */                          \
  X(uint8_t, terminated)     /* natural end on the last step */                     \
  X(uint8_t, truncated)      /* time limit reached on the last step */              \
  X(float, episode_return)   /* sum of rewards of the current/just-ended episode */ \
  X(int32_t, episode_length) /* steps of the current/just-ended episode */          \
  X(uint8_t, final_mask)     /* SameStep: final_observation row is valid */

struct EpisodeColumns {
  explicit EpisodeColumns(int64_t n) {
#define SHOAL_EPISODE_SIZE(type, name) name = AlignedBuffer<type>(n);
    SHOAL_EPISODE_COLUMNS(SHOAL_EPISODE_SIZE)
#undef SHOAL_EPISODE_SIZE
  }
#define SHOAL_EPISODE_COLUMN(type, name) AlignedBuffer<type> name;  // (N)
  SHOAL_EPISODE_COLUMNS(SHOAL_EPISODE_COLUMN)
#undef SHOAL_EPISODE_COLUMN
};

// What a picture of a policy over a grid env needs (spec().grid_rows x grid_cols cells, row-major):
// per cell whether the agent can stand there, the observation the env would show at the start
// of its episode with the agent moved there (zeros where it cannot stand) and the colour of the
// cell's tile.
struct CellProbe {
  std::vector<uint8_t> standable;       // (cells)
  std::vector<std::byte> observations;  // (cells x observation row)
  std::vector<uint8_t> tile_rgb;        // (cells x 3)
};

class BatchEnv {
 public:
  BatchEnv(EnvSpec spec, int64_t num_envs, AutoresetMode mode);
  virtual ~BatchEnv() = default;
  BatchEnv(const BatchEnv&) = delete;
  BatchEnv& operator=(const BatchEnv&) = delete;

  const EnvSpec& spec() const { return spec_; }
  int64_t num_envs() const { return num_envs_; }
  AutoresetMode autoreset_mode() const { return mode_; }

  // Threads and chunk size of every later call. Results do not depend on them. With
  // config.adaptive, step() runs on one thread while that measures faster than config.threads.
  void set_parallel(const ParallelConfig& config);
  const ParallelConfig& parallel() const { return parallel_; }
  // Which thread counts step() has been using (core/adaptive_threads.h).
  const AdaptiveThreads& step_threads() const { return step_threads_; }

  // Resets every env; env i gets seed + i (or seeds[i]) and starts its episode counter at 0.
  void reset(uint64_t seed);
  void reset(std::span<const uint64_t> seeds);
  // Resets the envs whose mask byte is non-zero; they start their next episode. The others keep
  // their state (one that has just ended still autoresets on its next step).
  void reset_masked(std::span<const uint8_t> mask);
  // The same, with new seeds as gymnasium's SyncVectorEnv.reset(seed, options={"reset_mask"}):
  // masked env i gets seed + i (or seeds[i]) and starts its episode counter at 0; an empty
  // seeds[i] keeps env i's own stream (its next episode). Seeds of unmasked envs are ignored.
  void reset_masked(std::span<const uint8_t> mask, uint64_t seed);
  void reset_masked(std::span<const uint8_t> mask, std::span<const std::optional<uint64_t>> seeds);
  // Steps every env with actions[i] in [0, num_actions). Throws InvalidArgument, stepping
  // nothing, on a wrong length, an action out of range, or (Disabled) a finished env.
  void step(std::span<const int32_t> actions);

  // Batch outputs of the last call (see EpisodeColumns for their meaning).
  std::span<const std::byte> observation_bytes() const;
  template <class T>
  std::span<const T> observation() const {
    const auto bytes = observation_bytes();
    return {reinterpret_cast<const T*>(bytes.data()), bytes.size() / sizeof(T)};
  }
  std::span<const float> reward() const { return columns_.reward.span(); }
  std::span<const uint8_t> terminated() const { return columns_.terminated.span(); }
  std::span<const uint8_t> truncated() const { return columns_.truncated.span(); }
  std::span<const float> episode_return() const { return columns_.episode_return.span(); }
  std::span<const int32_t> episode_length() const { return columns_.episode_length.span(); }
  // SameStep only (empty otherwise): terminal observations, valid where final_mask is set.
  std::span<const std::byte> final_observation_bytes() const { return final_obs_.span(); }
  std::span<const uint8_t> final_mask() const { return columns_.final_mask.span(); }
  // SameStep only: the info(key) values of the episodes that ended on the last step, taken
  // before their reset (state keys such as a map index change with it), valid where final_mask.
  std::span<const int32_t> final_info(const std::string& key) const;
  // Env-specific int32 per-env values named in spec().info_keys: episode statistics (the fish
  // maze's "errors", final on the ending step) or state (the MNIST game's "digit").
  std::span<const int32_t> info(const std::string& key) const;
  // Env-specific output arrays named in spec().outputs, (N x row) bytes each.
  std::span<const std::byte> output_bytes(const std::string& name) const;
  template <class T>
  std::span<const T> output(const std::string& name) const {
    const auto bytes = output_bytes(name);
    return {reinterpret_cast<const T*>(bytes.data()), bytes.size() / sizeof(T)};
  }

  // The whole batch as data (batch_envs/batch_state.cpp has the format): every env's state
  // columns, the runner's columns (seeds, episode counters, which with the episode length are
  // the RNG position, pending autoresets, statistics) and SameStep's final rows. load_state of a
  // blob puts the batch exactly where save_state found it, whatever the thread counts of the
  // two batches; a blob of another env id, config, batch size, autoreset mode or format version
  // is an InvalidArgument naming both values, and leaves this batch unchanged.
  std::vector<std::byte> save_state() const;
  // The cell probe of env i's grid (see CellProbe). InvalidArgument for an env without one or
  // an i out of range.
  CellProbe probe_cells(int64_t i) const;
  void load_state(std::span<const std::byte> blob);
  // The checks of load_state alone: throws as it would, changes nothing.
  void check_state(std::span<const std::byte> blob) const;

 protected:
  // One named state column of the batch as bytes (read by save_state, written by load_state).
  using StateColumnVisitor = std::function<void(const std::string& name, std::span<std::byte>)>;
  // Env-specific: visits every column of the env's state, in a fixed order.
  virtual void visit_state_columns(const StateColumnVisitor& visit) = 0;
  // Env-specific: rebuilds what the env derives from its columns (caches, per-env layouts)
  // after load_state has written them.
  virtual void after_load_state() {}
  // Env-specific: fills `out` for env i and returns true, or returns false (no grid probe).
  virtual bool probe_cells_into(int64_t /*i*/, CellProbe& /*out*/) const { return false; }

  // Env-specific kernels, run by the base class over chunks of the batch.
  // reset_range: start a new episode (dynamics and statistics) for envs in [begin, end) whose
  // mask byte is set (all when mask is null). step_range: one step of [begin, end).
  virtual void reset_range(int64_t begin, int64_t end, const uint8_t* mask) = 0;
  virtual void step_range(int64_t begin, int64_t end, const int32_t* actions) = 0;
  virtual const std::byte* observation_data() const = 0;
  virtual const int32_t* info_data(std::size_t key_index) const = 0;
  // Envs with spec().outputs override this; index is a position in that list.
  virtual const std::byte* output_data(std::size_t /*index*/) const { return nullptr; }

  EpisodeColumns& columns() { return columns_; }
  std::byte* final_observation_data() { return final_obs_.data(); }
  // (info key x N) int32, SameStep only.
  int32_t* final_info_data(std::size_t key_index) {
    return final_info_.data() + key_index * static_cast<std::size_t>(num_envs_);
  }

 private:
  void check_length(const char* what, std::size_t got) const;
  void check_masked_reset(std::span<const uint8_t> mask) const;
  std::size_t info_index(const std::string& key) const;
  void run_reset(const uint8_t* mask);
  void visit_all_columns(const StateColumnVisitor& visit);
  struct StateCopy;
  StateCopy plan_load(std::span<const std::byte> blob) const;

  EnvSpec spec_;
  int64_t num_envs_;
  AutoresetMode mode_;
  ParallelConfig parallel_;
  AdaptiveThreads step_threads_;
  bool was_reset_ = false;
  EpisodeColumns columns_;
  AlignedBuffer<std::byte> final_obs_;  // (N x obs row) SameStep only
  AlignedBuffer<int32_t> final_info_;   // (info keys x N) SameStep only
};

}  // namespace shoal
