#pragma once
// Counter-based random numbers: Random123's Philox4x32-10 keyed by an env's own seed.
//
// Every draw is a pure function of (seed, episode, step, draw index, stream), so an env's random
// stream does not depend on which thread steps it, how the batch is chunked, or which other envs
// share its batch. Nothing is stored between draws except the draw index.

#include <Random123/philox.h>

#include <array>
#include <cstdint>

namespace shoal {

// Independent streams under one seed, so that env dynamics and a policy's tie-breaks never
// share numbers.
// Level: the Monster Kong level generator (envs/monster_kong/level_generator.h).
enum class RngStream : std::uint32_t { Env = 0, Policy = 1, Bench = 2, Init = 3, Level = 4 };

class CounterRng {
 public:
  CounterRng(std::uint64_t seed, std::uint32_t episode, std::uint32_t step,
             RngStream stream = RngStream::Env)
      : key_{{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)}},
        episode_(episode),
        step_(step),
        stream_(static_cast<std::uint32_t>(stream)) {}

  // Four fresh 32-bit words; each call advances the draw index by one.
  std::array<std::uint32_t, 4> next4() {
    r123::Philox4x32::ctr_type ctr{{episode_, step_, draw_++, stream_}};
    auto out = r123::Philox4x32()(ctr, key_);
    return {out.v[0], out.v[1], out.v[2], out.v[3]};
  }

  std::uint32_t next_u32() { return next4()[0]; }
  // The counter's step. The vector-env runner gives an env's step generator the episode's step
  // number (1 for its first step), which steppers may read instead of keeping a count.
  std::uint32_t step() const { return step_; }

  // Uniform integer in [0, bound), bound > 0, by a 32x32 -> 64 multiply (Lemire). The bias is
  // below bound / 2^32, far under anything a test of these envs can see.
  std::uint32_t uniform_int(std::uint32_t bound) {
    return static_cast<std::uint32_t>((static_cast<std::uint64_t>(next_u32()) * bound) >> 32);
  }

  // Uniform float in [0, 1) from the top 24 bits.
  float uniform_float() { return static_cast<float>(next_u32() >> 8) * 0x1.0p-24f; }

 private:
  r123::Philox4x32::key_type key_;
  std::uint32_t episode_, step_, stream_;
  std::uint32_t draw_ = 0;
};

}  // namespace shoal
