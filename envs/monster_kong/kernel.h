#pragma once
// Monster Kong physics kernel: the reference game's frame semantics (docs/monster_kong.md).
//
// Everything is in pixels with 15-px cells. The player's state is a float centre (x, y), a
// vertical speed and two flags; every collision uses the centre truncated to whole pixels minus
// half the box size (integer division), and boxes overlap when they share at least one pixel.
// Static entities (walls, ladders, fire, monsters) are looked up in a padded per-layout cell
// grid of flag bits instead of being scanned as lists: a box of at most a cell's size covers at
// most 2 x 2 cells, visited in row-major order so that "the first wall" is the same one the
// reference game picks. The tests' scalar reference (tests/batch_envs/monster_kong_reference.*)
// scans entity lists instead, and the kernel must match it bit for bit.
//
// One frame is five stages, each a function below (kong_frame_t calls them in order):
//   1. kong_probe: what lies 2 px below the box;
//   2. kong_ladder_check;
//   3. kong_apply_action (move, jump start, climb);
//   4. kong_gravity: a grounded player with nothing below starts falling (checked where the
//      action left it); then, in the same frame, an airborne player resolves wall overlaps
//      (land / head bump) and moves by its speed;
//   5. kong_contacts: fire, monsters (stomp or death), princess.

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/aligned_buffer.h"
#include "core/step_result.h"
#include "envs/monster_kong/codes.h"

namespace shoal {

inline constexpr int32_t kKongCell = 15;  // cell size in pixels (the map format's unit)
inline constexpr int kKongNumActions = 6;
enum KongAction : int32_t {
  kKongLeft = 0,
  kKongRight = 1,
  kKongJump = 2,
  kKongUp = 3,
  kKongDown = 4,
  kKongStay = 5
};

// Flag bits of a layout cell.
inline constexpr uint8_t kKongWallBit = 1, kKongLadderBit = 2, kKongFireBit = 4,
                         kKongMonsterBit = 8;

// The constants of the physics; the defaults are the reference preset.
struct KongParams {
  float move_speed = 7.0f;      // px per left/right press
  float jump_speed = 7.0f;      // initial upward speed of a jump
  float gravity = 1.0f;         // speed lost per airborne frame
  float max_fall_speed = 8.0f;  // the speed is floored at -max_fall_speed
  float climb_speed = 3.5f;     // px per up/down press on a ladder
  float ladder_push = 3.0f;     // push down per qualifying ladder when a wall is just above
  float land_offset = 16.0f;    // centre distance to a wall after landing or a head bump
  float stomp_margin = 7.0f;    // a monster is stomped if player y + margin < monster y
  int32_t probe_px = 2;         // probe distance below / above the box
  int32_t player_w = 15, player_h = 15;
  int32_t princess_w = 18, princess_h = 23;
  float win_reward = 1.0f;
  float death_reward = 0.0f;
  int32_t action_repeat = 4;  // frames per agent step; rewards are summed
  int32_t max_frames = 2001;  // frames per episode before the time limit (0: none)
};

// One map as the kernel sees it, possibly mirrored (FM). The grid is padded by one empty cell on
// every side; cell coordinates are clamped into the padding, which is correct because everything
// outside the map is empty.
struct KongLayout {
  int32_t rows = 0, cols = 0;
  std::vector<uint8_t> flags;          // ((rows + 2) x (cols + 2)) flag bits, padded
  std::vector<int8_t> monster_index;   // same shape: index of the monster in a cell, or -1
  std::vector<uint8_t> codes;          // (rows x cols) map codes (after the mirror)
  int32_t player_cell = 0;             // the map's player start (row-major index)
  int32_t princess_cell = 0;           // the map's princess cell
  std::vector<int32_t> start_cells;    // RPP candidates: floor cells on the start's row
  std::vector<int32_t> monster_cells;  // (monsters) cell of monster k, row-major order

  uint8_t flag(int32_t r, int32_t c) const {
    r = std::clamp(r, -1, rows);
    c = std::clamp(c, -1, cols);
    return flags[(r + 1) * (cols + 2) + (c + 1)];
  }
  int32_t monster_at(int32_t r, int32_t c) const {
    r = std::clamp(r, -1, rows);
    c = std::clamp(c, -1, cols);
    return monster_index[(r + 1) * (cols + 2) + (c + 1)];
  }

  // Pixel -> padded cell lookups (built by kong_build_lookup), so that a box's cells cost a
  // clamp and a load each instead of a signed division. Floor division is monotonic, so
  // clamping the pixel to [-15, size * 15] gives the same cell as clamping the cell to
  // [-1, size]. col_of_px[x + 15] = padded column; row_of_px[y + 15] = padded row * stride.
  std::vector<int32_t> col_of_px, row_of_px;

  int32_t col_px(int32_t x) const {
    return col_of_px[std::clamp(x, -kKongCell, cols * kKongCell) + kKongCell];
  }
  int32_t row_px(int32_t y) const {
    return row_of_px[std::clamp(y, -kKongCell, rows * kKongCell) + kKongCell];
  }
};

// Centre of a cell coordinate (the reference game places every tile at cell * 15 + 7.5).
inline float kong_cell_centre(int32_t cell) {
  return static_cast<float>(cell * kKongCell) + 0.5f * kKongCell;
}

// Top-left pixel of an entity box from its float centre.
inline int32_t kong_box_origin(float centre, int32_t size) {
  return static_cast<int32_t>(centre) - size / 2;
}

// Floor division of a pixel coordinate by the cell size (pixels may be negative).
inline int32_t kong_cell_of(int32_t px) {
  return px >= 0 ? px / kKongCell : -((-px + kKongCell - 1) / kKongCell);
}

// The player's dynamic state, as the frame function works on it. Each field is also one SoA
// column of the batch state (envs/monster_kong/batch.h expands these lists, so a new field is
// one line here): the step fields change in a step and are stored back after it; the episode
// fields are set at reset and only read by steps.
#define SHOAL_KONG_STEP_FIELDS(X)                      \
  X(float, x) /* player centre, px */                  \
  X(float, y)                                          \
  X(float, speed)     /* upward speed, px per frame */ \
  X(uint8_t, jumping) /* airborne flag */              \
  X(uint8_t, on_ladder)                                \
  X(uint32_t, alive) /* bit k: monster k of the layout is still there */
#define SHOAL_KONG_EPISODE_FIELDS(X)                                \
  X(int32_t, princess_left) /* princess box, px (moves with SPR) */ \
  X(int32_t, princess_top)

struct KongBody {
#define SHOAL_KONG_DECLARE(type, name) type name = 0;
  SHOAL_KONG_STEP_FIELDS(SHOAL_KONG_DECLARE)
  SHOAL_KONG_EPISODE_FIELDS(SHOAL_KONG_DECLARE)
#undef SHOAL_KONG_DECLARE
};

// Fills a layout's pixel -> cell lookups from its size (call after setting rows and cols).
inline void kong_build_lookup(KongLayout& l) {
  const int32_t stride = l.cols + 2;
  l.col_of_px.resize(static_cast<std::size_t>(l.cols + 1) * kKongCell + 1);
  l.row_of_px.resize(static_cast<std::size_t>(l.rows + 1) * kKongCell + 1);
  for (std::size_t k = 0; k < l.col_of_px.size(); ++k)
    l.col_of_px[k] = kong_cell_of(static_cast<int32_t>(k) - kKongCell) + 1;
  for (std::size_t k = 0; k < l.row_of_px.size(); ++k)
    l.row_of_px[k] = (kong_cell_of(static_cast<int32_t>(k) - kKongCell) + 1) * stride;
}

// The padded cells a box covers: flat offsets of its first/last row and column. With
// kSmall (box at most one cell wide and high) it spans at most 2 x 2 cells.
struct KongSpan {
  int32_t r0, r1, c0, c1;
};

[[gnu::always_inline]] inline KongSpan kong_span(const KongLayout& l, int32_t left, int32_t top,
                                                 int32_t w, int32_t h) {
  return {l.row_px(top), l.row_px(top + h - 1), l.col_px(left), l.col_px(left + w - 1)};
}

// Union of the flags of a span's cells; kSmall reads the four corners (which may coincide).
template <bool kSmall>
[[gnu::always_inline]] inline uint8_t kong_span_flags(const KongLayout& l, const KongSpan& s) {
  const uint8_t* f = l.flags.data();
  if constexpr (kSmall) {
    return f[s.r0 + s.c0] | f[s.r0 + s.c1] | f[s.r1 + s.c0] | f[s.r1 + s.c1];
  } else {
    const int32_t stride = l.cols + 2;
    uint8_t u = 0;
    for (int32_t r = s.r0; r <= s.r1; r += stride)
      for (int32_t c = s.c0; c <= s.c1; ++c) u |= f[r + c];
    return u;
  }
}

// Union of the flags of the cells a (w x h) box at (left, top) overlaps.
inline uint8_t kong_box_flags(const KongLayout& l, int32_t left, int32_t top, int32_t w,
                              int32_t h) {
  return kong_span_flags<false>(l, kong_span(l, left, top, w, h));
}

// The map cells (unpadded, row-major bounds) the player box at (left, top) covers: what the
// rare-case loops of the stages below visit in the reference game's order.
struct KongCells {
  int32_t r0, r1, c0, c1;
};
inline KongCells kong_player_cells(const KongParams& p, int32_t left, int32_t top) {
  return {kong_cell_of(top), kong_cell_of(top + p.player_h - 1), kong_cell_of(left),
          kong_cell_of(left + p.player_w - 1)};
}

// What one frame knows about the player's box, shared by its stages. A box's columns depend on
// x only and its rows on y only, and most boxes of a frame share one of them, so each is
// computed once per position of the player and reused: the start probe, the move check, the
// fall probe and the contact box share them in the common grounded frame.
template <bool kSmall>
struct KongFrame {
  struct Cols {
    int32_t c0, c1;
  };
  struct Rows {
    int32_t r0, r1;
  };

  const KongLayout& l;
  const KongParams& p;
  KongBody& b;
  Cols cx{};          // columns of the box at b.x
  Rows ry_probe{};    // rows of the probe below, at the y it was last computed for
  Rows ry{};          // rows of the box itself at b.y
  uint8_t below = 0;  // flags of the probe below at the frame's start
  uint8_t here = 0;   // flags of the box at (b.x, b.y) while have_here is set
  bool have_here = false;
  bool y_moved = false;  // y differs from the one ry_probe was computed at

  [[gnu::always_inline]] Cols cols_at(float x) const {
    const int32_t left = kong_box_origin(x, p.player_w);
    return {l.col_px(left), l.col_px(left + p.player_w - 1)};
  }
  [[gnu::always_inline]] Rows rows_at(float y, int32_t dy) const {
    const int32_t top = kong_box_origin(y, p.player_h) + dy;
    return {l.row_px(top), l.row_px(top + p.player_h - 1)};
  }
  [[gnu::always_inline]] uint8_t flags(const Rows& r, const Cols& c) const {
    return kong_span_flags<kSmall>(l, KongSpan{r.r0, r.r1, c.c0, c.c1});
  }
  // The flags of the box where the player is now.
  [[gnu::always_inline]] uint8_t here_flags() {
    if (!have_here) here = flags(ry, cx);
    have_here = true;
    return here;
  }
};

// Stage 1: what lies 2 px below the box (the probe above is taken only where the ladder check
// needs it).
template <bool kSmall>
[[gnu::always_inline]] inline void kong_probe(KongFrame<kSmall>& f) {
  f.cx = f.cols_at(f.b.x);
  f.ry_probe = f.rows_at(f.b.y, f.p.probe_px);
  f.below = f.flags(f.ry_probe, f.cx);
}

// Stage 2: the ladder check. Each ladder in the probe below whose centre is not above the
// player's centre grabs it; the player is compared after the pushes of earlier ladders, as in
// the reference game's loop over its sprites.
template <bool kSmall>
[[gnu::always_inline]] inline void kong_ladder_check(KongFrame<kSmall>& f) {
  KongBody& b = f.b;
  const KongParams& p = f.p;
  if ((f.below & kKongLadderBit) && !(f.below & kKongWallBit)) [[unlikely]] {
    const bool walls_above = f.flags(f.rows_at(b.y, -p.probe_px), f.cx) & kKongWallBit;
    const float y_before = b.y;
    const int32_t left = kong_box_origin(b.x, p.player_w);
    const int32_t top = kong_box_origin(b.y, p.player_h) + p.probe_px;
    const auto [r0, r1, c0, c1] = kong_player_cells(p, left, top);
    for (int32_t r = r0; r <= r1; ++r)
      for (int32_t c = c0; c <= c1; ++c) {
        if (!(f.l.flag(r, c) & kKongLadderBit) || kong_cell_centre(r) < b.y) continue;
        b.on_ladder = 1;
        b.jumping = 0;
        if (walls_above) b.y += p.ladder_push;
      }
    f.y_moved = b.y != y_before;
  } else {
    b.on_ladder = 0;
  }
  f.ry = f.rows_at(b.y, 0);
}

// Stage 3: the key press. Sideways moves are undone when they end inside a wall; a jump needs
// a wall in the probe below; climbing up is undone when it leaves the ladders or enters a wall.
template <bool kSmall>
[[gnu::always_inline]] inline void kong_apply_action(KongFrame<kSmall>& f, int32_t action) {
  KongBody& b = f.b;
  const KongParams& p = f.p;
  if (action == kKongLeft || action == kKongRight) {
    const float dx = action == kKongLeft ? -p.move_speed : p.move_speed;
    const auto before = f.cx;
    b.x += dx;
    f.cx = f.cols_at(b.x);
    f.have_here = false;
    if (f.here_flags() & kKongWallBit) {
      b.x -= dx;
      f.cx = before;
      f.have_here = false;
    }
  }
  const bool wants_jump = (action == kKongJump && !b.on_ladder) ||
                          (action == kKongUp && (f.here_flags() & kKongLadderBit));
  if (wants_jump && !b.jumping && (f.below & kKongWallBit)) {
    b.jumping = 1;
    b.speed = p.jump_speed;
  }
  if (action == kKongUp && b.on_ladder) {
    b.y -= p.climb_speed;
    f.ry = f.rows_at(b.y, 0);
    f.have_here = false;
    const uint8_t here = f.here_flags();
    if (!(here & kKongLadderBit) || (here & kKongWallBit)) {
      b.y += p.climb_speed;
      f.ry = f.rows_at(b.y, 0);
      f.have_here = false;
    }
    f.y_moved = true;
  }
  if (action == kKongDown && b.on_ladder) {
    b.y += p.climb_speed;
    f.ry = f.rows_at(b.y, 0);
    f.have_here = false;
    f.y_moved = true;
  }
}

// Stage 4: gravity, off ladders only. First the fall start: a grounded player with neither a
// wall nor a ladder 2 px below its box (where the action left it) becomes airborne at speed 0.
// Then, in the same frame, an airborne player resolves the first wall its box overlaps in
// row-major order (one below lands it, one above bumps its head) and, if still airborne, moves
// by its speed. So the frame that finds no support already ends with speed -1.
template <bool kSmall>
[[gnu::always_inline]] inline void kong_gravity(KongFrame<kSmall>& f) {
  KongBody& b = f.b;
  const KongParams& p = f.p;
  if (b.on_ladder) return;
  if (!b.jumping) {
    if (f.y_moved) f.ry_probe = f.rows_at(b.y, p.probe_px);
    if (f.flags(f.ry_probe, f.cx) & (kKongWallBit | kKongLadderBit)) return;
    b.jumping = 1;
    b.speed = 0.0f;
  }
  if (f.here_flags() & kKongWallBit) [[unlikely]] {
    const int32_t left = kong_box_origin(b.x, p.player_w), top = kong_box_origin(b.y, p.player_h);
    const auto [r0, r1, c0, c1] = kong_player_cells(p, left, top);
    bool found = false;
    for (int32_t r = r0; r <= r1 && !found; ++r)
      for (int32_t c = c0; c <= c1 && !found; ++c) {
        if (!(f.l.flag(r, c) & kKongWallBit)) continue;
        found = true;
        const float wall_y = kong_cell_centre(r);
        if (wall_y > b.y) {
          b.jumping = 0;
          b.y = wall_y - p.land_offset;
        } else if (wall_y < b.y) {
          b.speed = 0.0f;
          b.y = wall_y + p.land_offset;
        }
      }
  }
  if (b.jumping) {
    b.y -= b.speed;
    b.speed = std::max(b.speed - p.gravity, -p.max_fall_speed);
  }
  f.ry = f.rows_at(b.y, 0);
  f.have_here = false;
  f.y_moved = true;
}

// Stage 5: contacts, in order: fire kills; a monster is stomped from above or kills; the
// princess wins. The first end wins, so a frame that kills does not also win.
template <bool kSmall>
[[gnu::always_inline]] inline int32_t kong_contacts(KongFrame<kSmall>& f) {
  KongBody& b = f.b;
  const KongParams& p = f.p;
  const uint8_t here = f.here_flags();
  if (here & kKongFireBit) return kKongBurnt;
  const int32_t left = kong_box_origin(b.x, p.player_w), top = kong_box_origin(b.y, p.player_h);
  if (here & kKongMonsterBit) [[unlikely]] {
    const auto [r0, r1, c0, c1] = kong_player_cells(p, left, top);
    for (int32_t r = r0; r <= r1; ++r)
      for (int32_t c = c0; c <= c1; ++c) {
        const int32_t k = f.l.monster_at(r, c);
        if (k < 0 || !((b.alive >> k) & 1u)) continue;
        if (b.y + p.stomp_margin < kong_cell_centre(r))
          b.alive &= ~(1u << k);
        else
          return kKongCaught;
      }
  }
  const bool princess = left < b.princess_left + p.princess_w &&
                        b.princess_left < left + p.player_w &&
                        top < b.princess_top + p.princess_h && b.princess_top < top + p.player_h;
  return princess ? kKongWin : kKongRunning;
}

// Advances one frame through the five stages. Returns a KongCause: non-zero when the frame ends
// the episode. kSmall: the player box is at most one cell in each direction (the presets), see
// kong_frame. The common frame (on a floor, nothing special around) costs a few box lookups; the
// rare cases (a ladder below, a wall to resolve in flight, a monster touched) take cell loops.
template <bool kSmall>
[[gnu::always_inline]] inline int32_t kong_frame_t(const KongLayout& l, const KongParams& p,
                                                   KongBody& b, int32_t action) {
  KongFrame<kSmall> f{l, p, b};
  kong_probe(f);
  kong_ladder_check(f);
  kong_apply_action(f, action);
  kong_gravity(f);
  return kong_contacts(f);
}

// True when the player box spans at most 2 x 2 cells, so kong_frame_t<true> applies.
inline bool kong_small_box(const KongParams& p) {
  return p.player_w <= kKongCell && p.player_h <= kKongCell;
}

// Advances one frame (see kong_frame_t). The layout needs its lookups (kong_build_lookup).
inline int32_t kong_frame(const KongLayout& l, const KongParams& p, KongBody& b, int32_t action) {
  return kong_small_box(p) ? kong_frame_t<true>(l, p, b, action)
                           : kong_frame_t<false>(l, p, b, action);
}

// One agent step: action_repeat frames (fewer if the episode ends), rewards summed.
// frames_before: frames the episode played before this step (the runner knows it as
// (step - 1) * action_repeat, since every earlier step played all its frames). The frame limit
// ends an episode after the frame that reaches it, as the reference game does, so with an action
// repeat above 1 the last agent step may play fewer frames; a win or death on that frame is both
// terminated and truncated.
template <bool kSmall>
[[gnu::always_inline]] inline StepResult kong_agent_step_t(const KongLayout& l, const KongParams& p,
                                                           KongBody& b, int32_t action,
                                                           int32_t& cause,
                                                           int32_t frames_before = 0) {
  int32_t frames = p.action_repeat;
  bool last = false;  // this step reaches the frame limit
  if (p.max_frames > 0 && p.max_frames - frames_before <= frames) [[unlikely]] {
    frames = p.max_frames - frames_before;
    last = true;
  }
  for (int32_t f = 0; f < frames; ++f) {
    const int32_t c = kong_frame_t<kSmall>(l, p, b, action);
    if (c != kKongRunning) [[unlikely]] {
      cause = c;
      return {0.0f + (c == kKongWin ? p.win_reward : p.death_reward), true,  // as a sum
              last && f + 1 == frames};
    }
  }
  return {0.0f, false, last};
}

inline StepResult kong_agent_step(const KongLayout& l, const KongParams& p, KongBody& b,
                                  int32_t action, int32_t& cause, int32_t frames_before = 0) {
  return kong_small_box(p) ? kong_agent_step_t<true>(l, p, b, action, cause, frames_before)
                           : kong_agent_step_t<false>(l, p, b, action, cause, frames_before);
}

}  // namespace shoal
