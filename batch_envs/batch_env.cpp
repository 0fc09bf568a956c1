#include "batch_envs/batch_env.h"

#include <algorithm>

#include "core/error.h"

namespace shoal {

BatchEnv::BatchEnv(EnvSpec spec, int64_t num_envs, AutoresetMode mode)
    : spec_(std::move(spec)), num_envs_(num_envs), mode_(mode), columns_(num_envs) {
  if (num_envs <= 0)
    throw InvalidArgument(spec_.id + ": num_envs = " + std::to_string(num_envs) +
                          ", expected at least 1");
  if (mode_ == AutoresetMode::SameStep) {
    final_obs_ = AlignedBuffer<std::byte>(static_cast<std::size_t>(num_envs) *
                                          spec_.observation.row_bytes());
    final_info_ =
        AlignedBuffer<int32_t>(spec_.info_keys.size() * static_cast<std::size_t>(num_envs));
  }
}

CellProbe BatchEnv::probe_cells(int64_t i) const {
  if (i < 0 || i >= num_envs_)
    throw InvalidArgument(spec_.id + ": probe_cells of env " + std::to_string(i) +
                          ", expected an env in [0, " + std::to_string(num_envs_) + ")");
  if (!was_reset_) throw InvalidArgument(spec_.id + ": probe_cells before the first reset(seed)");
  CellProbe probe;
  if (!probe_cells_into(i, probe))
    throw InvalidArgument(spec_.id + ": the env has no cell probe (only grid envs do)");
  return probe;
}

void BatchEnv::set_parallel(const ParallelConfig& config) {
  if (config.threads < 1)
    throw InvalidArgument("threads = " + std::to_string(config.threads) + ", expected >= 1");
  if (config.chunk < 0)
    throw InvalidArgument("chunk = " + std::to_string(config.chunk) + ", expected >= 0");
  parallel_ = config;
  step_threads_.configure(config.threads, config.adaptive);
}

void BatchEnv::check_length(const char* what, std::size_t got) const {
  if (static_cast<int64_t>(got) != num_envs_)
    throw InvalidArgument(spec_.id + ": " + what + " has length " + std::to_string(got) +
                          ", expected num_envs = " + std::to_string(num_envs_));
}

void BatchEnv::run_reset(const uint8_t* mask) {
  parallel_for(num_envs_, parallel_,
               [&](int64_t begin, int64_t end) { reset_range(begin, end, mask); });
  was_reset_ = true;
}

void BatchEnv::reset(uint64_t seed) {
  for (int64_t i = 0; i < num_envs_; ++i) {
    columns_.seed[i] = seed + static_cast<uint64_t>(i);
    columns_.episode[i] = 0;
  }
  run_reset(nullptr);
}

void BatchEnv::reset(std::span<const uint64_t> seeds) {
  check_length("seeds", seeds.size());
  for (int64_t i = 0; i < num_envs_; ++i) {
    columns_.seed[i] = seeds[i];
    columns_.episode[i] = 0;
  }
  run_reset(nullptr);
}

void BatchEnv::check_masked_reset(std::span<const uint8_t> mask) const {
  check_length("reset mask", mask.size());
  if (!was_reset_) throw InvalidArgument(spec_.id + ": reset_masked before the first reset(seed)");
}

void BatchEnv::reset_masked(std::span<const uint8_t> mask) {
  check_masked_reset(mask);
  // A masked env begins a new episode: a fresh counter gives it fresh randomness.
  for (int64_t i = 0; i < num_envs_; ++i)
    if (mask[i]) ++columns_.episode[i];
  run_reset(mask.data());
}

void BatchEnv::reset_masked(std::span<const uint8_t> mask, uint64_t seed) {
  check_masked_reset(mask);
  for (int64_t i = 0; i < num_envs_; ++i)
    if (mask[i]) {
      columns_.seed[i] = seed + static_cast<uint64_t>(i);
      columns_.episode[i] = 0;
    }
  run_reset(mask.data());
}

void BatchEnv::reset_masked(std::span<const uint8_t> mask,
                            std::span<const std::optional<uint64_t>> seeds) {
  check_masked_reset(mask);
  check_length("seeds", seeds.size());
  // A new seed starts the env's stream over; none continues it with the next episode.
  for (int64_t i = 0; i < num_envs_; ++i) {
    if (!mask[i]) continue;
    if (seeds[i]) {
      columns_.seed[i] = *seeds[i];
      columns_.episode[i] = 0;
    } else {
      ++columns_.episode[i];
    }
  }
  run_reset(mask.data());
}

void BatchEnv::step(std::span<const int32_t> actions) {
  check_length("actions", actions.size());
  if (!was_reset_) throw InvalidArgument(spec_.id + ": step before the first reset(seed)");

  // Validate every chunk, then step, in one parallel region; a bad call steps nothing.
  // The checks are branch-free reductions (an unsigned max and an or) so they vectorise.
  const auto n = static_cast<uint32_t>(spec_.num_actions);
  const bool disabled = mode_ == AutoresetMode::Disabled;
  const int32_t* a = actions.data();
  const uint8_t* pending = columns_.pending.data();
  auto check = [&](int64_t begin, int64_t end) {
    uint32_t max_action = 0;
    for (int64_t i = begin; i < end; ++i)
      max_action = std::max(max_action, static_cast<uint32_t>(a[i]));
    uint8_t finished = 0;
    if (disabled)
      for (int64_t i = begin; i < end; ++i) finished |= pending[i] == kFinished;
    return max_action < n && finished == 0;
  };
  bool stepped = false;
  step_threads_.run([&](int threads) {
    ParallelConfig config = parallel_;
    config.threads = threads;
    stepped = parallel_check_then_for(
        num_envs_, config, check, [&](int64_t begin, int64_t end) { step_range(begin, end, a); });
  });
  if (stepped) return;

  // Rejected: find the first offending env for the message.
  for (int64_t i = 0; i < num_envs_; ++i) {
    if (static_cast<uint32_t>(a[i]) >= n)
      throw InvalidArgument(spec_.id + ": action " + std::to_string(a[i]) + " of env " +
                            std::to_string(i) + " is out of range [0, " + std::to_string(n - 1) +
                            "]");
    if (disabled && pending[i] == kFinished)
      throw InvalidArgument(spec_.id + ": env " + std::to_string(i) +
                            " has finished its episode and autoreset is Disabled; "
                            "reset it with reset_masked before stepping");
  }
}

std::span<const std::byte> BatchEnv::observation_bytes() const {
  return {observation_data(), static_cast<std::size_t>(num_envs_) * spec_.observation.row_bytes()};
}

std::size_t BatchEnv::info_index(const std::string& key) const {
  for (std::size_t k = 0; k < spec_.info_keys.size(); ++k)
    if (spec_.info_keys[k] == key) return k;
  std::string keys;
  for (const auto& k : spec_.info_keys) keys += (keys.empty() ? "" : ", ") + k;
  throw InvalidArgument(spec_.id + ": no info key '" + key + "'; valid keys: " + keys);
}

std::span<const int32_t> BatchEnv::info(const std::string& key) const {
  return {info_data(info_index(key)), static_cast<std::size_t>(num_envs_)};
}

std::span<const int32_t> BatchEnv::final_info(const std::string& key) const {
  const std::size_t k = info_index(key);
  if (mode_ != AutoresetMode::SameStep) return {};
  return {final_info_.data() + k * static_cast<std::size_t>(num_envs_),
          static_cast<std::size_t>(num_envs_)};
}

std::span<const std::byte> BatchEnv::output_bytes(const std::string& name) const {
  for (std::size_t k = 0; k < spec_.outputs.size(); ++k)
    if (spec_.outputs[k].name == name)
      return {output_data(k), static_cast<std::size_t>(num_envs_) * spec_.outputs[k].row_bytes()};
  std::string names;
  for (const auto& o : spec_.outputs) names += (names.empty() ? "" : ", ") + o.name;
  throw InvalidArgument(spec_.id + ": no output '" + name +
                        "'; outputs: " + (names.empty() ? "none" : names));
}

}  // namespace shoal
