#pragma once
// The box lookups of Monster Kong's SIMD frame (envs/monster_kong/lanes.h).
//
// A box of at most one cell covers 1 or 2 columns and 1 or 2 rows, and the union of those
// cells' flags is one byte of KongSpanTable (four planes of the padded cell grid, by whether the
// box spans a second column and a second row), so a lookup is one gather instead of four loads.
// Pixel to cell is floor division by 15, done by a multiply (kong_div15, exact over the range
// the clamp leaves).

#include <cstdint>
#include <vector>

#include "envs/monster_kong/kernel.h"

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

}  // namespace shoal
