#pragma once
// What Monster Kong's observations and maps mean, for anyone who reads them (the map parser, the
// kernels, learners that encode observations or read episode ends): the cell codes of maps and
// `grid` rows, the size of the `symbolic` row's tail (its bytes are listed in
// envs/monster_kong/symbolic.h), and why an episode ended (info "cause").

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

// Why an episode ended (info "cause"); the time limit is the runner's and reported as truncated,
// with cause kKongRunning.
enum KongCause : int32_t {
  kKongRunning = 0,
  kKongWin = 1,
  kKongBurnt = 2,   // touched fire
  kKongCaught = 3,  // touched a monster from the side or below
};

// A `symbolic` row is rows * cols cell codes followed by this many bytes of the player's state.
inline constexpr int32_t kKongSymbolicTail = 7;

// True for every solid code (1, 4..7, 9).
inline bool kong_is_wall_code(uint8_t code) {
  return code == kKongWall || code == kKongBoundary || (code >= kKongWall4 && code <= kKongWall7);
}

}  // namespace shoal
