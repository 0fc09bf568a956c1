#pragma once
// World-model test helpers: a toy "glyph" data set in MNIST format (digit d is a bright square
// at one of ten places, jittered by a pixel, plus noise), so that an encoder can learn it in a
// few hundred steps and the tests need no download; small model shapes and a random model.

#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.h"
#include "envs/mnist_game/mnist_env_util.h"
#include "learners/world_model/model.h"

namespace shoal::testing {

inline MnistSet make_glyph_set(int32_t per_digit = 12) {
  MnistSet set;
  set.images.count = 10 * per_digit;
  set.images.rows = set.images.cols = kMnistSide;
  set.images.pixels.assign(static_cast<std::size_t>(set.images.count) * kMnistImageBytes, 0);
  for (int32_t k = 0; k < set.images.count; ++k) {
    const int32_t d = k % 10;
    set.labels.push_back(static_cast<uint8_t>(d));
    CounterRng rng(99, static_cast<uint32_t>(k), 0, RngStream::Bench);
    const int32_t r0 = 2 + (d / 4) * 9 + static_cast<int32_t>(rng.uniform_int(3)) - 1;
    const int32_t c0 = 2 + (d % 4) * 6 + static_cast<int32_t>(rng.uniform_int(3)) - 1;
    uint8_t* img = set.images.pixels.data() + static_cast<std::size_t>(k) * kMnistImageBytes;
    for (int32_t p = 0; p < kMnistImageBytes; ++p)
      img[p] = static_cast<uint8_t>(rng.uniform_int(40));
    for (int32_t r = std::max(0, r0); r < std::min(28, r0 + 6); ++r)
      for (int32_t c = std::max(0, c0); c < std::min(28, c0 + 6); ++c) img[r * 28 + c] = 255;
  }
  set.source = "glyphs";
  return set;
}

inline wm::ModelShape small_shape(int64_t actions = 4) { return {actions, 16, 4, 16}; }

inline wm::ParamVector random_params(const wm::WorldModel& m, uint64_t seed) {
  wm::ParamVector p(m.num_params());
  m.init(p, seed);
  // Non-trivial biases too, so that their gradients and the rollout tables are exercised.
  CounterRng rng(seed, 1, 0, RngStream::Bench);
  for (const auto& t : m.layout().tensors())
    if (t.cols == 1)
      for (int64_t i = 0; i < t.size(); ++i) p[t.offset + i] += 0.2f * (rng.uniform_float() - 0.5f);
  return p;
}

}  // namespace shoal::testing
