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
// Box lookups: a box of at most one cell covers 1 or 2 columns and 1 or 2 rows, and the union
// of those cells' flags is one byte of KongSpanTable (four planes of the padded cell grid, by
// whether the box spans a second column and a second row), so a lookup is one gather instead of
// four loads. Pixel to cell is floor division by 15, done by a multiply (kong_div15, exact over
// the range the clamp leaves).

#include <cstdint>
#include <vector>

#include "envs/monster_kong/kernel.h"

#if defined(__AVX512F__)
#include <immintrin.h>
#endif

namespace shoal {

// n / 15 for 0 <= n <= kKongDiv15Max, as a multiply and a shift (checked over the whole range
// by the tests). A clamped pixel plus 15 is at most 256 * 15 for the largest map (255 cells).
inline constexpr int32_t kKongDiv15Mul = 139811, kKongDiv15Shift = 21, kKongDiv15Max = 10000;
constexpr int32_t kong_div15(int32_t n) { return (n * kKongDiv15Mul) >> kKongDiv15Shift; }

// Per layout, four planes of the padded cell grid: plane p at padded cell k holds the union of
// the flags of cell k, its right neighbour when p & 1, the cell below when p & 2, and the one
// below-right when p == 3. Built for a map set whose layouts all have one size.
struct KongSpanTable {
  int32_t stride = 0;  // padded columns
  int32_t plane = 0;   // padded cells per plane
  // (layouts x 4 x plane) bytes, then 3 bytes of padding so that a 32-bit gather at the last
  // byte stays inside the buffer.
  std::vector<uint8_t> flags;

  bool empty() const { return flags.empty(); }
  int32_t layout_base(int32_t layout) const { return layout * 4 * plane; }
  // The flags of a span (KongLayout offsets: rows times the stride) of a box of at most one cell
  // on the layout at `base`, as one lane looks them up.
  uint8_t at(int32_t base, const KongSpan& s) const {
    return flags[base + s.r0 + s.c0 + (s.c1 != s.c0 ? plane : 0) + (s.r1 != s.r0 ? 2 * plane : 0)];
  }
};

// Fills layout k's four planes of t (t sized for it) from the layout's flags.
inline void kong_span_planes(KongSpanTable& t, int32_t k, const KongLayout& l) {
  const int32_t rows = l.rows + 2;
  const uint8_t* f = l.flags.data();
  uint8_t* out = t.flags.data() + t.layout_base(k);
  for (int32_t r = 0; r < rows; ++r)
    for (int32_t c = 0; c < t.stride; ++c) {
      const auto at = [&](int32_t dr, int32_t dc) -> uint8_t {
        const int32_t rr = r + dr, cc = c + dc;
        return rr < rows && cc < t.stride ? f[rr * t.stride + cc] : 0;
      };
      const int32_t cell = r * t.stride + c;
      out[cell] = at(0, 0);
      out[t.plane + cell] = at(0, 0) | at(0, 1);
      out[2 * t.plane + cell] = at(0, 0) | at(1, 0);
      out[3 * t.plane + cell] = at(0, 0) | at(0, 1) | at(1, 0) | at(1, 1);
    }
}

inline KongSpanTable kong_span_table(const std::vector<KongLayout>& layouts) {
  KongSpanTable t;
  if (layouts.empty()) return t;
  const int32_t rows = layouts[0].rows + 2;
  t.stride = layouts[0].cols + 2;
  t.plane = rows * t.stride;
  t.flags.assign(layouts.size() * 4 * static_cast<std::size_t>(t.plane) + 3, 0);
  for (std::size_t k = 0; k < layouts.size(); ++k)
    kong_span_planes(t, static_cast<int32_t>(k), layouts[k]);
  return t;
}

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

// One frame of the lanes in `active` (bit k: lane k), the five stages of kong_frame_t<true>
// with masks, stored for every lane but those touching a monster; returns those (rare) lanes,
// whose slots are untouched and which the caller redoes with kong_frame_t<true>. cause[k] is
// set for the stored lanes. Sections no lane needs (ladders, climbing, landing) are skipped.
inline uint16_t kong_frame_lanes(const KongSpanTable& t, const KongParams& p, int32_t rows,
                                 int32_t cols, KongLanes& s, uint16_t active, int32_t* cause) {
  const __m512i zero = _mm512_setzero_si512();
  const __m512i wall = _mm512_set1_epi32(kKongWallBit), ladder = _mm512_set1_epi32(kKongLadderBit),
                fire = _mm512_set1_epi32(kKongFireBit),
                monster = _mm512_set1_epi32(kKongMonsterBit);
  const __m512i plane = _mm512_set1_epi32(t.plane), plane2 = _mm512_set1_epi32(2 * t.plane);
  const __m512i stride = _mm512_set1_epi32(t.stride);
  const __m512i div_mul = _mm512_set1_epi32(kKongDiv15Mul);
  const __m512i cell = _mm512_set1_epi32(kKongCell), one = _mm512_set1_epi32(1);
  const __m512i col_hi = _mm512_set1_epi32(cols * kKongCell),
                row_hi = _mm512_set1_epi32(rows * kKongCell);
  const __m512i lo = _mm512_set1_epi32(-kKongCell);
  const __m512i half_w = _mm512_set1_epi32(p.player_w / 2),
                half_h = _mm512_set1_epi32(p.player_h / 2);
  const __m512i w1 = _mm512_set1_epi32(p.player_w - 1), h1 = _mm512_set1_epi32(p.player_h - 1);
  const __m512i probe = _mm512_set1_epi32(p.probe_px);
  const uint8_t* table = t.flags.data();
  const __m512i base = _mm512_load_si512(s.base);

  // Padded column, padded row index and padded row offset (row * stride) of a pixel, as
  // KongLayout::col_px / row_px compute them.
  const auto padded = [&](__m512i px, __m512i hi) {
    const __m512i n = _mm512_add_epi32(_mm512_min_epi32(_mm512_max_epi32(px, lo), hi), cell);
    return _mm512_srli_epi32(_mm512_mullo_epi32(n, div_mul), kKongDiv15Shift);
  };
  const auto col = [&](__m512i px) { return padded(px, col_hi); };
  const auto row = [&](__m512i px) { return _mm512_mullo_epi32(padded(px, row_hi), stride); };
  // Flags of the box over row offsets r0..r1 and columns c0..c1 (one byte of the table), for
  // the lanes of `m`.
  const auto flags_of = [&](__mmask16 m, __m512i r0, __m512i r1, __m512i c0, __m512i c1) {
    __m512i at = _mm512_add_epi32(_mm512_add_epi32(base, r0), c0);
    at = _mm512_mask_add_epi32(at, _mm512_cmpneq_epi32_mask(c0, c1), at, plane);
    at = _mm512_mask_add_epi32(at, _mm512_cmpneq_epi32_mask(r0, r1), at, plane2);
    return _mm512_and_si512(_mm512_mask_i32gather_epi32(zero, m, at, table, 1),
                            _mm512_set1_epi32(0xff));
  };
  const auto flags = [&](__m512i r0, __m512i r1, __m512i c0, __m512i c1) {
    return flags_of(active, r0, r1, c0, c1);
  };
  const auto has = [&](__m512i f, __m512i bit) { return _mm512_test_epi32_mask(f, bit); };
  const auto origin = [&](__m512 centre, __m512i half) {
    return _mm512_sub_epi32(_mm512_cvttps_epi32(centre), half);
  };
  // kong_cell_centre of padded row indices (the map row is one less).
  const auto centre = [&](__m512i padded_row) {
    return _mm512_add_ps(
        _mm512_cvtepi32_ps(_mm512_mullo_epi32(_mm512_sub_epi32(padded_row, one), cell)),
        _mm512_set1_ps(0.5f * kKongCell));
  };

  __m512 x = _mm512_load_ps(s.x), y = _mm512_load_ps(s.y), speed = _mm512_load_ps(s.speed);
  const __m512i all = _mm512_set1_epi32(-1);
  __mmask16 jumping = _mm512_test_epi32_mask(_mm512_load_si512(s.jumping), all);
  __mmask16 on_ladder = _mm512_test_epi32_mask(_mm512_load_si512(s.on_ladder), all);
  const __m512i action = _mm512_load_si512(s.action);
  const auto pressed = [&](int32_t a) {
    return _mm512_cmpeq_epi32_mask(action, _mm512_set1_epi32(a));
  };

  // 1. The probe below.
  const __m512i left = origin(x, half_w);
  __m512i c0 = col(left), c1 = col(_mm512_add_epi32(left, w1));
  const __m512i top = origin(y, half_h);
  const __m512i below = flags(row(_mm512_add_epi32(top, probe)),
                              row(_mm512_add_epi32(_mm512_add_epi32(top, probe), h1)), c0, c1);

  // 2. The ladder check: lanes with a ladder and no wall below visit the probe box's cells in
  // row-major order; each ladder cell whose centre is not above the player (after the pushes of
  // earlier ones) grabs it. The other lanes let go.
  const __mmask16 ladder_below = active & has(below, ladder) & ~has(below, wall);
  on_ladder &= ladder_below;
  if (ladder_below != 0) [[unlikely]] {
    const __m512i up = _mm512_sub_epi32(top, probe);
    const __mmask16 walls_above =
        has(flags_of(ladder_below, row(up), row(_mm512_add_epi32(up, h1)), c0, c1), wall);
    const __m512i pa = padded(_mm512_add_epi32(top, probe), row_hi);
    const __m512i pb = padded(_mm512_add_epi32(_mm512_add_epi32(top, probe), h1), row_hi);
    const __mmask16 two_cols = _mm512_cmpneq_epi32_mask(c0, c1);
    const __mmask16 two_rows = _mm512_cmpneq_epi32_mask(pa, pb);
    const __m512 push = _mm512_set1_ps(p.ladder_push);
    const auto visit = [&](__mmask16 m, __m512i r, __m512i c) {
      const __m512i at = _mm512_add_epi32(_mm512_add_epi32(base, _mm512_mullo_epi32(r, stride)), c);
      const __m512i f = _mm512_and_si512(_mm512_mask_i32gather_epi32(zero, m, at, table, 1),
                                         _mm512_set1_epi32(0xff));
      const __mmask16 grab = m & has(f, ladder) & ~_mm512_cmp_ps_mask(centre(r), y, _CMP_LT_OQ);
      on_ladder |= grab;
      jumping &= ~grab;
      y = _mm512_mask_add_ps(y, grab & walls_above, y, push);
    };
    visit(ladder_below, pa, c0);
    visit(ladder_below & two_cols, pa, c1);
    visit(ladder_below & two_rows, pb, c0);
    visit(ladder_below & two_rows & two_cols, pb, c1);
  }
  __m512i top_now = origin(y, half_h);
  __m512i r0 = row(top_now), r1 = row(_mm512_add_epi32(top_now, h1));

  // 3. The key press: a sideways move, undone (x - dx, as the scalar frame computes it) when it
  // ends in a wall; the jump start; climbing on a ladder (up is undone when it leaves the
  // ladders or enters a wall).
  const __mmask16 go_left = pressed(kKongLeft);
  const __mmask16 sideways = go_left | pressed(kKongRight);
  const __m512 dx =
      _mm512_mask_blend_ps(go_left, _mm512_set1_ps(p.move_speed), _mm512_set1_ps(-p.move_speed));
  const __m512 x_moved = _mm512_add_ps(x, dx);
  const __m512i left_moved = origin(x_moved, half_w);
  const __m512i m0 = col(left_moved), m1 = col(_mm512_add_epi32(left_moved, w1));
  const __m512i here_moved = flags(r0, r1, m0, m1);
  const __mmask16 moved = sideways & ~has(here_moved, wall);
  x = _mm512_mask_blend_ps(sideways, x,
                           _mm512_mask_blend_ps(moved, _mm512_sub_ps(x_moved, dx), x_moved));
  c0 = _mm512_mask_blend_epi32(moved, c0, m0);
  c1 = _mm512_mask_blend_epi32(moved, c1, m1);
  __m512i here = _mm512_mask_blend_epi32(moved, flags(r0, r1, c0, c1), here_moved);
  const __mmask16 wants_jump =
      (pressed(kKongJump) & ~on_ladder) | (pressed(kKongUp) & has(here, ladder));
  const __mmask16 jump = wants_jump & ~jumping & has(below, wall);
  jumping |= jump;
  speed = _mm512_mask_blend_ps(jump, speed, _mm512_set1_ps(p.jump_speed));
  const __mmask16 climb_up = active & on_ladder & pressed(kKongUp);
  const __mmask16 climb_down = active & on_ladder & pressed(kKongDown);
  if ((climb_up | climb_down) != 0) [[unlikely]] {
    const __m512 climb = _mm512_set1_ps(p.climb_speed);
    const __m512 y_up = _mm512_sub_ps(y, climb);
    const __m512i top_up = origin(y_up, half_h);
    const __m512i here_up =
        flags_of(climb_up, row(top_up), row(_mm512_add_epi32(top_up, h1)), c0, c1);
    const __mmask16 undone = climb_up & (~has(here_up, ladder) | has(here_up, wall));
    y = _mm512_mask_blend_ps(climb_up, y,
                             _mm512_mask_blend_ps(undone, y_up, _mm512_add_ps(y_up, climb)));
    y = _mm512_mask_add_ps(y, climb_down, y, climb);
    top_now = origin(y, half_h);
    r0 = row(top_now);
    r1 = row(_mm512_add_epi32(top_now, h1));
    here = _mm512_mask_blend_epi32(climb_up | climb_down, here,
                                   flags_of(climb_up | climb_down, r0, r1, c0, c1));
  }

  // 4. Gravity, off ladders: a grounded player with no wall or ladder 2 px below (where the
  // action left it) starts falling at speed 0; an airborne one resolves the first wall its box
  // overlaps in row-major order (only that wall's row matters: the top row if it holds a wall)
  // and, if still airborne, moves by its speed.
  const __m512i probe_top = _mm512_add_epi32(top_now, probe);
  const __mmask16 supported =
      has(flags(row(probe_top), row(_mm512_add_epi32(probe_top, h1)), c0, c1),
          _mm512_set1_epi32(kKongWallBit | kKongLadderBit));
  const __mmask16 falls = ~on_ladder & ~jumping & ~supported;
  jumping |= falls;
  speed = _mm512_mask_blend_ps(falls, speed, _mm512_setzero_ps());
  const __mmask16 air = active & ~on_ladder & jumping;
  const __mmask16 in_wall = air & has(here, wall);
  if (in_wall != 0) [[unlikely]] {
    const __m512i ra = padded(top_now, row_hi), rb = padded(_mm512_add_epi32(top_now, h1), row_hi);
    const __mmask16 top_wall = has(flags_of(in_wall, r0, r0, c0, c1), wall);
    const __m512 wall_y = centre(_mm512_mask_blend_epi32(top_wall, rb, ra));
    const __mmask16 lands = in_wall & _mm512_cmp_ps_mask(wall_y, y, _CMP_GT_OQ);
    const __mmask16 bumps = in_wall & _mm512_cmp_ps_mask(wall_y, y, _CMP_LT_OQ);
    const __m512 offset = _mm512_set1_ps(p.land_offset);
    jumping &= ~lands;
    y = _mm512_mask_sub_ps(y, lands, wall_y, offset);
    speed = _mm512_mask_blend_ps(bumps, speed, _mm512_setzero_ps());
    y = _mm512_mask_add_ps(y, bumps, wall_y, offset);
  }
  const __mmask16 moves = air & jumping;
  y = _mm512_mask_sub_ps(y, moves, y, speed);
  // std::max(a, b) is (a < b ? b : a), which differs from vmaxps when a == b (signed zeros).
  const __m512 slower = _mm512_sub_ps(speed, _mm512_set1_ps(p.gravity));
  const __m512 floor_speed = _mm512_set1_ps(-p.max_fall_speed);
  const __mmask16 capped = _mm512_cmp_ps_mask(slower, floor_speed, _CMP_LT_OQ);
  speed = _mm512_mask_blend_ps(moves, speed, _mm512_mask_blend_ps(capped, slower, floor_speed));

  // 5. Contacts at the final box: fire, then a monster (rare), then the princess.
  const __m512i top_end = origin(y, half_h);
  const __m512i here_end = _mm512_mask_blend_epi32(
      air, here, flags(row(top_end), row(_mm512_add_epi32(top_end, h1)), c0, c1));
  const __mmask16 burnt = has(here_end, fire);
  const __mmask16 rare = active & ~burnt & has(here_end, monster);
  const __m512i left_end = origin(x, half_w);
  const __m512i pl = _mm512_load_si512(s.princess_left), pt = _mm512_load_si512(s.princess_top);
  const __mmask16 princess =
      _mm512_cmplt_epi32_mask(left_end, _mm512_add_epi32(pl, _mm512_set1_epi32(p.princess_w))) &
      _mm512_cmplt_epi32_mask(pl, _mm512_add_epi32(left_end, _mm512_set1_epi32(p.player_w))) &
      _mm512_cmplt_epi32_mask(top_end, _mm512_add_epi32(pt, _mm512_set1_epi32(p.princess_h))) &
      _mm512_cmplt_epi32_mask(pt, _mm512_add_epi32(top_end, _mm512_set1_epi32(p.player_h)));
  __m512i c = _mm512_mask_blend_epi32(princess, zero, _mm512_set1_epi32(kKongWin));
  c = _mm512_mask_blend_epi32(burnt, c, _mm512_set1_epi32(kKongBurnt));

  const __mmask16 store = active & ~rare;
  _mm512_mask_store_ps(s.x, store, x);
  _mm512_mask_store_ps(s.y, store, y);
  _mm512_mask_store_ps(s.speed, store, speed);
  _mm512_mask_store_epi32(s.jumping, store, _mm512_maskz_set1_epi32(jumping, 1));
  _mm512_mask_store_epi32(s.on_ladder, store, _mm512_maskz_set1_epi32(on_ladder, 1));
  _mm512_mask_storeu_epi32(cause, store, c);
  return rare;
}
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic pop
#endif
#else
inline constexpr bool kKongHasLanes = false;
#endif

}  // namespace shoal
