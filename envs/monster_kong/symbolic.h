#pragma once
// The tail of Monster Kong's `symbolic` observation: what the `grid` observation leaves out of
// the player's state, so that one observation (without a frame stack) determines the next.
//
// A `symbolic` row is the `grid` row's rows * cols live cell codes followed by kKongSymbolicTail
// bytes, written here from the player's body:
//   [0] row, [1] column of the cell holding the centre (clamped to the map, as `grid`);
//   [2] x offset, [3] y offset of the centre inside that cell, in half pixels, in [0, 29]
//       (centres move in steps of whole and half pixels, so this is exact for the presets);
//   [4] vertical speed, round(16 * speed) + 128 clamped to [0, 255] (speeds are in [-8, 8]);
//   [5] jumping (airborne) flag, [6] on-ladder flag.

#include <algorithm>
#include <cmath>
#include <cstdint>

#include "envs/monster_kong/codes.h"
#include "envs/monster_kong/kernel.h"

namespace shoal {

inline constexpr float kKongSpeedScale = 16.0f;  // speed byte = 16 * speed + 128

// Writes the tail (kKongSymbolicTail bytes at `tail`) of body b on layout l.
inline void kong_write_symbolic_tail(const KongLayout& l, const KongBody& b, uint8_t* tail) {
  // The centre clamped into the map, in half pixels; the cell and the offset follow from it.
  const int32_t hx =
      std::clamp(static_cast<int32_t>(std::floor(2.0f * b.x)), 0, 2 * l.cols * kKongCell - 1);
  const int32_t hy =
      std::clamp(static_cast<int32_t>(std::floor(2.0f * b.y)), 0, 2 * l.rows * kKongCell - 1);
  tail[0] = static_cast<uint8_t>(hy / (2 * kKongCell));
  tail[1] = static_cast<uint8_t>(hx / (2 * kKongCell));
  tail[2] = static_cast<uint8_t>(hx % (2 * kKongCell));
  tail[3] = static_cast<uint8_t>(hy % (2 * kKongCell));
  const float speed = std::round(kKongSpeedScale * b.speed) + 128.0f;
  tail[4] = static_cast<uint8_t>(std::clamp(speed, 0.0f, 255.0f));
  tail[5] = b.jumping ? 1 : 0;
  tail[6] = b.on_ladder ? 1 : 0;
}

}  // namespace shoal
