#pragma once
// The cell codes of Monster Kong maps (docs/monster_kong.md), shared by the map parser and the kernels.

#include <cstdint>

namespace shoal {

enum KongCode : uint8_t {
  kKongEmpty = 0,
  kKongWall = 1,
  kKongLadder = 2,
  kKongWall4 = 4,  // 4..7: walls drawn with other looks; they behave like 1
  kKongWall7 = 7,
  kKongBoundary = 9,
  kKongMonster = 11,
  kKongFire = 12,
  kKongPrincess = 20,
  kKongPlayer = 21,
};

// True for every solid code (1, 4..7, 9).
inline bool kong_is_wall_code(uint8_t code) {
  return code == kKongWall || code == kKongBoundary || (code >= kKongWall4 && code <= kKongWall7);
}

}  // namespace shoal
