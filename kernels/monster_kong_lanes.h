#pragma once
// Monster Kong's frame for 16 envs at once (AVX-512), bit for bit the scalar kong_frame_t<true>.
//
// The scalar frame is branchy per env, so its batch loop cannot vectorise. Most frames take the
// same path, though: no ladder below, no wall to resolve in flight, no monster touched. That
// path is a handful of box lookups and float updates, which run here on 16 lanes with masks
// instead of branches. A lane whose frame leaves it (a ladder below the box, a wall overlapped
// while airborne, a monster touched) is flagged rare and redone by the scalar frame from the
// state it had before, so every lane ends the frame exactly as kong_frame_t<true> leaves it.
//
// Box lookups: a box of at most one cell covers 1 or 2 columns and 1 or 2 rows, and the union
// of those cells' flags is one byte of KongSpanTable (four planes of the padded cell grid, by
// whether the box spans a second column and a second row), so a lookup is one gather instead of
// four loads. Pixel to cell is floor division by 15, done by a multiply (kong_div15, exact over
// the range the clamp leaves).

#include <cstdint>
#include <vector>

#include "kernels/monster_kong.h"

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

inline KongSpanTable kong_span_table(const std::vector<KongLayout>& layouts) {
  KongSpanTable t;
  if (layouts.empty()) return t;
  const int32_t rows = layouts[0].rows + 2;
  t.stride = layouts[0].cols + 2;
  t.plane = rows * t.stride;
  t.flags.assign(layouts.size() * 4 * static_cast<std::size_t>(t.plane) + 3, 0);
  for (std::size_t k = 0; k < layouts.size(); ++k) {
    const uint8_t* f = layouts[k].flags.data();
    uint8_t* out = t.flags.data() + t.layout_base(static_cast<int32_t>(k));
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

// One frame of the lanes in `active` (bit k: lane k): the common path with masks, stored for
// the lanes that stay on it; returns the lanes that left it (rare), whose slots are untouched
// and which the caller redoes with kong_frame_t<true>. cause[k] is set for the stored lanes.
inline uint16_t kong_frame_lanes(const KongSpanTable& t, const KongParams& p, int32_t rows,
                                 int32_t cols, KongLanes& s, uint16_t active, int32_t* cause) {
  const __m512i zero = _mm512_setzero_si512();
  const __m512i wall = _mm512_set1_epi32(kKongWallBit), ladder = _mm512_set1_epi32(kKongLadderBit),
                fire = _mm512_set1_epi32(kKongFireBit),
                monster = _mm512_set1_epi32(kKongMonsterBit);
  const __m512i plane = _mm512_set1_epi32(t.plane), plane2 = _mm512_set1_epi32(2 * t.plane);
  const __m512i stride = _mm512_set1_epi32(t.stride);
  const __m512i div_mul = _mm512_set1_epi32(kKongDiv15Mul);
  const __m512i cell = _mm512_set1_epi32(kKongCell);
  const __m512i col_hi = _mm512_set1_epi32(cols * kKongCell),
                row_hi = _mm512_set1_epi32(rows * kKongCell);
  const __m512i lo = _mm512_set1_epi32(-kKongCell);
  const __m512i half_w = _mm512_set1_epi32(p.player_w / 2),
                half_h = _mm512_set1_epi32(p.player_h / 2);
  const __m512i w1 = _mm512_set1_epi32(p.player_w - 1), h1 = _mm512_set1_epi32(p.player_h - 1);
  const __m512i probe = _mm512_set1_epi32(p.probe_px);
  const uint8_t* table = t.flags.data();

  // Padded column / padded row * stride of a pixel (KongLayout::col_px / row_px).
  const auto col = [&](__m512i px) {
    const __m512i n = _mm512_add_epi32(_mm512_min_epi32(_mm512_max_epi32(px, lo), col_hi), cell);
    return _mm512_srli_epi32(_mm512_mullo_epi32(n, div_mul), kKongDiv15Shift);
  };
  const auto row = [&](__m512i px) {
    const __m512i n = _mm512_add_epi32(_mm512_min_epi32(_mm512_max_epi32(px, lo), row_hi), cell);
    return _mm512_mullo_epi32(_mm512_srli_epi32(_mm512_mullo_epi32(n, div_mul), kKongDiv15Shift),
                              stride);
  };
  const __m512i base = _mm512_load_si512(s.base);
  // Flags of the box over rows r0..r1 (offsets) and columns c0..c1: one byte of the table.
  const auto flags = [&](__m512i r0, __m512i r1, __m512i c0, __m512i c1) {
    __m512i at = _mm512_add_epi32(_mm512_add_epi32(base, r0), c0);
    at = _mm512_mask_add_epi32(at, _mm512_cmpneq_epi32_mask(c0, c1), at, plane);
    at = _mm512_mask_add_epi32(at, _mm512_cmpneq_epi32_mask(r0, r1), at, plane2);
    return _mm512_and_si512(_mm512_mask_i32gather_epi32(zero, active, at, table, 1),
                            _mm512_set1_epi32(0xff));
  };
  const auto has = [&](__m512i f, __m512i bit) { return _mm512_test_epi32_mask(f, bit); };
  const auto origin = [&](__m512 centre, __m512i half) {
    return _mm512_sub_epi32(_mm512_cvttps_epi32(centre), half);
  };

  __m512 x = _mm512_load_ps(s.x), y = _mm512_load_ps(s.y), speed = _mm512_load_ps(s.speed);
  __mmask16 jumping = _mm512_test_epi32_mask(_mm512_load_si512(s.jumping), _mm512_set1_epi32(-1));
  const __m512i action = _mm512_load_si512(s.action);

  // 1. The probe below; 2. a ladder below without a wall leaves the common path, which then
  // has on_ladder = 0 for the rest of the frame (no climbing, gravity applies).
  const __m512i left = origin(x, half_w);
  __m512i c0 = col(left), c1 = col(_mm512_add_epi32(left, w1));
  const __m512i top = origin(y, half_h);
  const __m512i p0 = row(_mm512_add_epi32(top, probe));
  const __m512i p1 = row(_mm512_add_epi32(_mm512_add_epi32(top, probe), h1));
  const __m512i below = flags(p0, p1, c0, c1);
  __mmask16 rare = has(below, ladder) & ~has(below, wall);
  const __m512i r0 = row(top), r1 = row(_mm512_add_epi32(top, h1));

  // 3. A sideways press, undone (x - dx, as the scalar frame computes it) when it ends in a
  // wall; then the jump start.
  const __mmask16 go_left = _mm512_cmpeq_epi32_mask(action, _mm512_set1_epi32(kKongLeft));
  const __mmask16 sideways =
      go_left | _mm512_cmpeq_epi32_mask(action, _mm512_set1_epi32(kKongRight));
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
  const __m512i here = _mm512_mask_blend_epi32(moved, flags(r0, r1, c0, c1), here_moved);
  const __mmask16 wants_jump =
      _mm512_cmpeq_epi32_mask(action, _mm512_set1_epi32(kKongJump)) |
      (_mm512_cmpeq_epi32_mask(action, _mm512_set1_epi32(kKongUp)) & has(here, ladder));
  const __mmask16 jump = wants_jump & ~jumping & has(below, wall);
  jumping |= jump;
  speed = _mm512_mask_blend_ps(jump, speed, _mm512_set1_ps(p.jump_speed));

  // 4. Gravity: a grounded player with no wall or ladder below (at its new column, the rows of
  // the frame's start) starts falling at speed 0; an airborne one overlapping a wall leaves the
  // common path, the others move by their speed.
  const __mmask16 supported =
      has(flags(p0, p1, c0, c1), _mm512_set1_epi32(kKongWallBit | kKongLadderBit));
  const __mmask16 grounded = ~jumping & supported;
  const __mmask16 falls = ~jumping & ~supported;
  jumping |= falls;
  speed = _mm512_mask_blend_ps(falls, speed, _mm512_setzero_ps());
  const __mmask16 air = jumping & ~grounded;
  rare |= air & has(here, wall);
  y = _mm512_mask_sub_ps(y, air, y, speed);
  // std::max(a, b) is (a < b ? b : a), which differs from vmaxps when a == b (signed zeros).
  const __m512 slower = _mm512_sub_ps(speed, _mm512_set1_ps(p.gravity));
  const __m512 floor_speed = _mm512_set1_ps(-p.max_fall_speed);
  const __mmask16 capped = _mm512_cmp_ps_mask(slower, floor_speed, _CMP_LT_OQ);
  speed = _mm512_mask_blend_ps(air, speed, _mm512_mask_blend_ps(capped, slower, floor_speed));

  // 5. Contacts at the final box: fire, then a monster (rare), then the princess.
  const __m512i top_end = origin(y, half_h);
  const __m512i here_end = _mm512_mask_blend_epi32(
      air, here, flags(row(top_end), row(_mm512_add_epi32(top_end, h1)), c0, c1));
  const __mmask16 burnt = has(here_end, fire);
  rare |= ~burnt & has(here_end, monster);
  const __m512i left_end = origin(x, half_w);
  const __m512i pl = _mm512_load_si512(s.princess_left), pt = _mm512_load_si512(s.princess_top);
  const __mmask16 princess =
      _mm512_cmplt_epi32_mask(left_end, _mm512_add_epi32(pl, _mm512_set1_epi32(p.princess_w))) &
      _mm512_cmplt_epi32_mask(pl, _mm512_add_epi32(left_end, _mm512_set1_epi32(p.player_w))) &
      _mm512_cmplt_epi32_mask(top_end, _mm512_add_epi32(pt, _mm512_set1_epi32(p.princess_h))) &
      _mm512_cmplt_epi32_mask(pt, _mm512_add_epi32(top_end, _mm512_set1_epi32(p.player_h)));
  __m512i c = _mm512_mask_blend_epi32(princess, zero, _mm512_set1_epi32(kKongWin));
  c = _mm512_mask_blend_epi32(burnt, c, _mm512_set1_epi32(kKongBurnt));

  rare &= active;
  const __mmask16 store = active & ~rare;
  _mm512_mask_store_ps(s.x, store, x);
  _mm512_mask_store_ps(s.y, store, y);
  _mm512_mask_store_ps(s.speed, store, speed);
  _mm512_mask_store_epi32(s.jumping, store, _mm512_maskz_set1_epi32(jumping, 1));
  _mm512_mask_store_epi32(s.on_ladder, store, zero);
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
