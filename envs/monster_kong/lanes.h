#pragma once
// Monster Kong's frame for 16 envs at once (AVX-512), bit for bit the scalar kong_frame_t<true>.
//
// The scalar frame is branchy per env, so its batch loop cannot vectorise. Here its five stages
// run on 16 lanes with masks instead of branches: a handful of box lookups and float updates
// per frame, and the sections no lane of the 16 needs this frame (the ladder check's cell visits,
// climbing, the landing on a wall) are skipped whole. Only a lane touching a monster (stomp or
// death, which depend on the monsters still alive) is flagged rare and redone by the scalar
// frame from the state it had before, so every lane ends the frame exactly as kong_frame_t<true>
// leaves it.
//
// The frame mirrors the scalar one: KongLaneFrame is KongFrame's twin (what the stages share),
// and each stage is a function of the same name with a kong_lanes_ prefix, all inlined into
// kong_frame_lanes. Box lookups are one gather each (envs/monster_kong/span_table.h).

#include <cstdint>

#include "envs/monster_kong/kernel.h"
#include "envs/monster_kong/span_table.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace shoal {

// The state of 16 envs during one frame, one slot per lane. Slots of absent lanes hold any
// values (their lookups stay inside the tables; their results are never stored).
struct KongLanes {
  alignas(64) float x[16], y[16], speed[16];
  alignas(64) int32_t jumping[16], on_ladder[16];
  alignas(64) uint32_t alive[16];
  alignas(64) int32_t base[16];  // KongSpanTable::layout_base of the lane's layout
  alignas(64) int32_t action[16];
  alignas(64) int32_t princess_left[16], princess_top[16];

  KongBody body(int k) const {
    KongBody b;
    b.x = x[k];
    b.y = y[k];
    b.speed = speed[k];
    b.jumping = static_cast<uint8_t>(jumping[k]);
    b.on_ladder = static_cast<uint8_t>(on_ladder[k]);
    b.alive = alive[k];
    b.princess_left = princess_left[k];
    b.princess_top = princess_top[k];
    return b;
  }
  void set_body(int k, const KongBody& b) {
    x[k] = b.x;
    y[k] = b.y;
    speed[k] = b.speed;
    jumping[k] = b.jumping;
    on_ladder[k] = b.on_ladder;
    alive[k] = b.alive;
  }
};

#if defined(__AVX512F__)
inline constexpr bool kKongHasLanes = true;

// GCC 12 warns about the deliberately undefined pass-through operand inside its own AVX-512
// intrinsics (_mm512_undefined_epi32); the warning is about the header, not this code.
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#endif

// What one frame of 16 lanes knows, shared by its stages: KongFrame's twin. The constants are
// broadcast once per frame; the lane state lives in registers between the stages (every stage
// is inlined into kong_frame_lanes, so the struct is taken apart by the compiler).
struct KongLaneFrame {
  // The table, the lanes' layout bases and the broadcast constants.
  const uint8_t* table;
  const KongParams& p;
  __mmask16 active;
  __m512i base, plane, plane2, stride, cell, one, col_hi, row_hi, lo;
  __m512i half_w, half_h, w1, h1, probe;
  __m512i wall, ladder, fire, monster;

  // The lanes' state and action.
  __m512 x, y, speed;
  __mmask16 jumping, on_ladder;
  __m512i action;

  // The box as the stages leave it: columns, top and rows at y, the probe below at the start,
  // the flags of the box at (x, y), and the airborne lanes of the gravity stage.
  __m512i c0{}, c1{}, top{}, top_now{}, r0{}, r1{}, below{}, here{};
  __mmask16 air = 0;

  KongLaneFrame(const KongSpanTable& t, const KongParams& params, int32_t rows, int32_t cols,
                const KongLanes& s, uint16_t lanes)
      : table(t.flags.data()), p(params), active(lanes) {
    base = _mm512_load_si512(s.base);
    plane = _mm512_set1_epi32(t.plane);
    plane2 = _mm512_set1_epi32(2 * t.plane);
    stride = _mm512_set1_epi32(t.stride);
    cell = _mm512_set1_epi32(kKongCell);
    one = _mm512_set1_epi32(1);
    col_hi = _mm512_set1_epi32(cols * kKongCell);
    row_hi = _mm512_set1_epi32(rows * kKongCell);
    lo = _mm512_set1_epi32(-kKongCell);
    half_w = _mm512_set1_epi32(p.player_w / 2);
    half_h = _mm512_set1_epi32(p.player_h / 2);
    w1 = _mm512_set1_epi32(p.player_w - 1);
    h1 = _mm512_set1_epi32(p.player_h - 1);
    probe = _mm512_set1_epi32(p.probe_px);
    wall = _mm512_set1_epi32(kKongWallBit);
    ladder = _mm512_set1_epi32(kKongLadderBit);
    fire = _mm512_set1_epi32(kKongFireBit);
    monster = _mm512_set1_epi32(kKongMonsterBit);
    x = _mm512_load_ps(s.x);
    y = _mm512_load_ps(s.y);
    speed = _mm512_load_ps(s.speed);
    const __m512i all = _mm512_set1_epi32(-1);
    jumping = _mm512_test_epi32_mask(_mm512_load_si512(s.jumping), all);
    on_ladder = _mm512_test_epi32_mask(_mm512_load_si512(s.on_ladder), all);
    action = _mm512_load_si512(s.action);
  }

  // Padded column, padded row index and padded row offset (row * stride) of a pixel, as
  // KongLayout::col_px / row_px compute them.
  [[gnu::always_inline]] __m512i padded(__m512i px, __m512i hi) const {
    const __m512i n = _mm512_add_epi32(_mm512_min_epi32(_mm512_max_epi32(px, lo), hi), cell);
    return _mm512_srli_epi32(_mm512_mullo_epi32(n, _mm512_set1_epi32(kKongDiv15Mul)),
                             kKongDiv15Shift);
  }
  [[gnu::always_inline]] __m512i col(__m512i px) const { return padded(px, col_hi); }
  [[gnu::always_inline]] __m512i row(__m512i px) const {
    return _mm512_mullo_epi32(padded(px, row_hi), stride);
  }
  // The flags of padded cell offsets `at` (one gathered byte each), for the lanes of `m`.
  [[gnu::always_inline]] __m512i gather(__mmask16 m, __m512i at) const {
    return _mm512_and_si512(_mm512_mask_i32gather_epi32(_mm512_setzero_si512(), m, at, table, 1),
                            _mm512_set1_epi32(0xff));
  }
  // Flags of the box over row offsets r0..r1 and columns c0..c1 (one byte of the table), for
  // the lanes of `m`.
  [[gnu::always_inline]] __m512i flags_of(__mmask16 m, __m512i ra, __m512i rb, __m512i ca,
                                          __m512i cb) const {
    __m512i at = _mm512_add_epi32(_mm512_add_epi32(base, ra), ca);
    at = _mm512_mask_add_epi32(at, _mm512_cmpneq_epi32_mask(ca, cb), at, plane);
    at = _mm512_mask_add_epi32(at, _mm512_cmpneq_epi32_mask(ra, rb), at, plane2);
    return gather(m, at);
  }
  [[gnu::always_inline]] __m512i flags(__m512i ra, __m512i rb, __m512i ca, __m512i cb) const {
    return flags_of(active, ra, rb, ca, cb);
  }
  // The flags of the box whose top is at `top_px`, at the current columns.
  [[gnu::always_inline]] __m512i flags_at_top(__mmask16 m, __m512i top_px) const {
    return flags_of(m, row(top_px), row(_mm512_add_epi32(top_px, h1)), c0, c1);
  }
  [[gnu::always_inline]] static __mmask16 has(__m512i f, __m512i bit) {
    return _mm512_test_epi32_mask(f, bit);
  }
  [[gnu::always_inline]] static __m512i origin(__m512 centre, __m512i half) {
    return _mm512_sub_epi32(_mm512_cvttps_epi32(centre), half);
  }
  // kong_cell_centre of padded row indices (the map row is one less).
  [[gnu::always_inline]] __m512 centre(__m512i padded_row) const {
    return _mm512_add_ps(
        _mm512_cvtepi32_ps(_mm512_mullo_epi32(_mm512_sub_epi32(padded_row, one), cell)),
        _mm512_set1_ps(0.5f * kKongCell));
  }
  [[gnu::always_inline]] __mmask16 pressed(int32_t a) const {
    return _mm512_cmpeq_epi32_mask(action, _mm512_set1_epi32(a));
  }
  // The ladder check's visit of padded cell (row index r, column c) for the lanes of m: a
  // ladder whose centre is not above the player grabs it, pushed up where walls are above.
  [[gnu::always_inline]] void grab_ladder(__mmask16 m, __m512i r, __m512i c, __mmask16 walls_above,
                                          __m512 push) {
    const __m512i at = _mm512_add_epi32(_mm512_add_epi32(base, _mm512_mullo_epi32(r, stride)), c);
    const __mmask16 grab =
        m & has(gather(m, at), ladder) & ~_mm512_cmp_ps_mask(centre(r), y, _CMP_LT_OQ);
    on_ladder |= grab;
    jumping &= ~grab;
    y = _mm512_mask_add_ps(y, grab & walls_above, y, push);
  }
  // Rows of the box at the current y.
  [[gnu::always_inline]] void rows_now() {
    top_now = origin(y, half_h);
    r0 = row(top_now);
    r1 = row(_mm512_add_epi32(top_now, h1));
  }
};

// Stage 1: what lies 2 px below the box.
[[gnu::always_inline]] inline void kong_lanes_probe(KongLaneFrame& f) {
  const __m512i left = f.origin(f.x, f.half_w);
  f.c0 = f.col(left);
  f.c1 = f.col(_mm512_add_epi32(left, f.w1));
  f.top = f.origin(f.y, f.half_h);
  f.below = f.flags_at_top(f.active, _mm512_add_epi32(f.top, f.probe));
}

// Stage 2: the ladder check. Lanes with a ladder and no wall below visit the probe box's cells
// in row-major order; each ladder cell whose centre is not above the player (after the pushes of
// earlier ones) grabs it. The other lanes let go. Skipped when no lane has a ladder below.
[[gnu::always_inline]] inline void kong_lanes_ladder_check(KongLaneFrame& f) {
  const __mmask16 ladder_below = f.active & f.has(f.below, f.ladder) & ~f.has(f.below, f.wall);
  f.on_ladder &= ladder_below;
  if (ladder_below != 0) [[unlikely]] {
    const __mmask16 walls_above =
        f.has(f.flags_at_top(ladder_below, _mm512_sub_epi32(f.top, f.probe)), f.wall);
    const __m512i probe_top = _mm512_add_epi32(f.top, f.probe);
    const __m512i pa = f.padded(probe_top, f.row_hi);
    const __m512i pb = f.padded(_mm512_add_epi32(probe_top, f.h1), f.row_hi);
    const __mmask16 two_cols = _mm512_cmpneq_epi32_mask(f.c0, f.c1);
    const __mmask16 two_rows = _mm512_cmpneq_epi32_mask(pa, pb);
    const __m512 push = _mm512_set1_ps(f.p.ladder_push);
    f.grab_ladder(ladder_below, pa, f.c0, walls_above, push);
    f.grab_ladder(ladder_below & two_cols, pa, f.c1, walls_above, push);
    f.grab_ladder(ladder_below & two_rows, pb, f.c0, walls_above, push);
    f.grab_ladder(ladder_below & two_rows & two_cols, pb, f.c1, walls_above, push);
  }
  f.rows_now();
}

// Stage 3: the key press. A sideways move is undone (x - dx, as the scalar frame computes it)
// when it ends in a wall; a jump needs a wall in the probe below; climbing up is undone when it
// leaves the ladders or enters a wall. Climbing is skipped when no lane climbs.
[[gnu::always_inline]] inline void kong_lanes_apply_action(KongLaneFrame& f) {
  const KongParams& p = f.p;
  const __mmask16 go_left = f.pressed(kKongLeft);
  const __mmask16 sideways = go_left | f.pressed(kKongRight);
  const __m512 dx =
      _mm512_mask_blend_ps(go_left, _mm512_set1_ps(p.move_speed), _mm512_set1_ps(-p.move_speed));
  const __m512 x_moved = _mm512_add_ps(f.x, dx);
  const __m512i left_moved = f.origin(x_moved, f.half_w);
  const __m512i m0 = f.col(left_moved), m1 = f.col(_mm512_add_epi32(left_moved, f.w1));
  const __m512i here_moved = f.flags(f.r0, f.r1, m0, m1);
  const __mmask16 moved = sideways & ~f.has(here_moved, f.wall);
  f.x = _mm512_mask_blend_ps(sideways, f.x,
                             _mm512_mask_blend_ps(moved, _mm512_sub_ps(x_moved, dx), x_moved));
  f.c0 = _mm512_mask_blend_epi32(moved, f.c0, m0);
  f.c1 = _mm512_mask_blend_epi32(moved, f.c1, m1);
  f.here = _mm512_mask_blend_epi32(moved, f.flags(f.r0, f.r1, f.c0, f.c1), here_moved);

  const __mmask16 wants_jump =
      (f.pressed(kKongJump) & ~f.on_ladder) | (f.pressed(kKongUp) & f.has(f.here, f.ladder));
  const __mmask16 jump = wants_jump & ~f.jumping & f.has(f.below, f.wall);
  f.jumping |= jump;
  f.speed = _mm512_mask_blend_ps(jump, f.speed, _mm512_set1_ps(p.jump_speed));

  const __mmask16 climb_up = f.active & f.on_ladder & f.pressed(kKongUp);
  const __mmask16 climb_down = f.active & f.on_ladder & f.pressed(kKongDown);
  if ((climb_up | climb_down) != 0) [[unlikely]] {
    const __m512 climb = _mm512_set1_ps(p.climb_speed);
    const __m512 y_up = _mm512_sub_ps(f.y, climb);
    const __m512i here_up = f.flags_at_top(climb_up, f.origin(y_up, f.half_h));
    const __mmask16 undone = climb_up & (~f.has(here_up, f.ladder) | f.has(here_up, f.wall));
    f.y = _mm512_mask_blend_ps(climb_up, f.y,
                               _mm512_mask_blend_ps(undone, y_up, _mm512_add_ps(y_up, climb)));
    f.y = _mm512_mask_add_ps(f.y, climb_down, f.y, climb);
    f.rows_now();
    f.here = _mm512_mask_blend_epi32(climb_up | climb_down, f.here,
                                     f.flags_of(climb_up | climb_down, f.r0, f.r1, f.c0, f.c1));
  }
}

// Stage 4: gravity, off ladders. A grounded player with no wall or ladder 2 px below (where the
// action left it) starts falling at speed 0; an airborne one resolves the first wall its box
// overlaps in row-major order (only that wall's row matters: the top row if it holds a wall)
// and, if still airborne, moves by its speed. The wall resolution is skipped when no lane needs
// it.
[[gnu::always_inline]] inline void kong_lanes_gravity(KongLaneFrame& f) {
  const KongParams& p = f.p;
  const __mmask16 supported = f.has(f.flags_at_top(f.active, _mm512_add_epi32(f.top_now, f.probe)),
                                    _mm512_set1_epi32(kKongWallBit | kKongLadderBit));
  const __mmask16 falls = ~f.on_ladder & ~f.jumping & ~supported;
  f.jumping |= falls;
  f.speed = _mm512_mask_blend_ps(falls, f.speed, _mm512_setzero_ps());
  f.air = f.active & ~f.on_ladder & f.jumping;
  const __mmask16 in_wall = f.air & f.has(f.here, f.wall);
  if (in_wall != 0) [[unlikely]] {
    const __m512i ra = f.padded(f.top_now, f.row_hi);
    const __m512i rb = f.padded(_mm512_add_epi32(f.top_now, f.h1), f.row_hi);
    const __mmask16 top_wall = f.has(f.flags_of(in_wall, f.r0, f.r0, f.c0, f.c1), f.wall);
    const __m512 wall_y = f.centre(_mm512_mask_blend_epi32(top_wall, rb, ra));
    const __mmask16 lands = in_wall & _mm512_cmp_ps_mask(wall_y, f.y, _CMP_GT_OQ);
    const __mmask16 bumps = in_wall & _mm512_cmp_ps_mask(wall_y, f.y, _CMP_LT_OQ);
    const __m512 offset = _mm512_set1_ps(p.land_offset);
    f.jumping &= ~lands;
    f.y = _mm512_mask_sub_ps(f.y, lands, wall_y, offset);
    f.speed = _mm512_mask_blend_ps(bumps, f.speed, _mm512_setzero_ps());
    f.y = _mm512_mask_add_ps(f.y, bumps, wall_y, offset);
  }
  const __mmask16 moves = f.air & f.jumping;
  f.y = _mm512_mask_sub_ps(f.y, moves, f.y, f.speed);
  // std::max(a, b) is (a < b ? b : a), which differs from vmaxps when a == b (signed zeros).
  const __m512 slower = _mm512_sub_ps(f.speed, _mm512_set1_ps(p.gravity));
  const __m512 floor_speed = _mm512_set1_ps(-p.max_fall_speed);
  const __mmask16 capped = _mm512_cmp_ps_mask(slower, floor_speed, _CMP_LT_OQ);
  f.speed = _mm512_mask_blend_ps(moves, f.speed, _mm512_mask_blend_ps(capped, slower, floor_speed));
}

// Stage 5: contacts at the final box: fire, then a monster (rare: the lane is left for the
// scalar frame), then the princess. Stores every other active lane and its cause; returns the
// rare lanes.
[[gnu::always_inline]] inline uint16_t kong_lanes_contacts(KongLaneFrame& f, KongLanes& s,
                                                           int32_t* cause) {
  const KongParams& p = f.p;
  const __m512i top_end = f.origin(f.y, f.half_h);
  const __m512i here_end =
      _mm512_mask_blend_epi32(f.air, f.here, f.flags_at_top(f.active, top_end));
  const __mmask16 burnt = f.has(here_end, f.fire);
  const __mmask16 rare = f.active & ~burnt & f.has(here_end, f.monster);
  const __m512i left_end = f.origin(f.x, f.half_w);
  const __m512i pl = _mm512_load_si512(s.princess_left), pt = _mm512_load_si512(s.princess_top);
  const __mmask16 princess =
      _mm512_cmplt_epi32_mask(left_end, _mm512_add_epi32(pl, _mm512_set1_epi32(p.princess_w))) &
      _mm512_cmplt_epi32_mask(pl, _mm512_add_epi32(left_end, _mm512_set1_epi32(p.player_w))) &
      _mm512_cmplt_epi32_mask(top_end, _mm512_add_epi32(pt, _mm512_set1_epi32(p.princess_h))) &
      _mm512_cmplt_epi32_mask(pt, _mm512_add_epi32(top_end, _mm512_set1_epi32(p.player_h)));
  __m512i c =
      _mm512_mask_blend_epi32(princess, _mm512_setzero_si512(), _mm512_set1_epi32(kKongWin));
  c = _mm512_mask_blend_epi32(burnt, c, _mm512_set1_epi32(kKongBurnt));

  const __mmask16 store = f.active & ~rare;
  _mm512_mask_store_ps(s.x, store, f.x);
  _mm512_mask_store_ps(s.y, store, f.y);
  _mm512_mask_store_ps(s.speed, store, f.speed);
  _mm512_mask_store_epi32(s.jumping, store, _mm512_maskz_set1_epi32(f.jumping, 1));
  _mm512_mask_store_epi32(s.on_ladder, store, _mm512_maskz_set1_epi32(f.on_ladder, 1));
  _mm512_mask_storeu_epi32(cause, store, c);
  return rare;
}

// One frame of the lanes in `active` (bit k: lane k): the five stages of kong_frame_t<true>
// with masks, stored for every lane but those touching a monster; returns those (rare) lanes,
// whose slots are untouched and which the caller redoes with kong_frame_t<true>. cause[k] is
// set for the stored lanes.
inline uint16_t kong_frame_lanes(const KongSpanTable& t, const KongParams& p, int32_t rows,
                                 int32_t cols, KongLanes& s, uint16_t active, int32_t* cause) {
  KongLaneFrame f(t, p, rows, cols, s, active);
  kong_lanes_probe(f);
  kong_lanes_ladder_check(f);
  kong_lanes_apply_action(f);
  kong_lanes_gravity(f);
  return kong_lanes_contacts(f, s, cause);
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#else
inline constexpr bool kKongHasLanes = false;
#endif

}  // namespace shoal
