#pragma once
// Monster Kong pictures: the small grayscale observation frame and the full-resolution RGB
// screen, both drawn from a layout's tiles and the entity boxes with flat shading.
//
// The screen of an R x C map is (C * 15 - 10) x (R * 15 - 10) pixels (230 x 230 for 16 x 16):
// the reference game cuts its last 10 pixels. The S x S observation samples that screen at the
// centres of an S x S grid (nearest neighbour), so a box covers the output pixels whose sample
// point falls inside it. The static tiles are drawn once per layout into a background; a frame
// is that background plus the alive monsters, the princess and the player.

#include <algorithm>
#include <array>
#include <cstdint>
#include <cstring>
#include <vector>

#include "core/stream_copy.h"
#include "envs/monster_kong/kernel.h"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

namespace shoal {

// Gray levels of the observation, one per kind of thing (distinct, far apart).
inline constexpr uint8_t kKongGrayEmpty = 0, kKongGrayWall = 96, kKongGrayLadder = 144,
                         kKongGrayFire = 192, kKongGrayMonster = 48, kKongGrayPrincess = 224,
                         kKongGrayPlayer = 255;

inline int32_t kong_screen_width(int32_t cols) { return cols * kKongCell - 10; }
inline int32_t kong_screen_height(int32_t rows) { return rows * kKongCell - 10; }

// Sample points of an S x S frame over a W x H screen, and their inverse (the first output
// pixel whose sample lies at or after a screen coordinate).
struct KongSampler {
  int32_t size = 0, width = 0, height = 0;
  std::vector<int32_t> sx, sy;            // (S) screen coordinate sampled by output column/row
  std::vector<int32_t> first_u, first_v;  // (W + 1), (H + 1)

  KongSampler() = default;
  KongSampler(int32_t s, int32_t w, int32_t h) : size(s), width(w), height(h) {
    sx.resize(s);
    sy.resize(s);
    for (int32_t u = 0; u < s; ++u) {
      sx[u] = ((2 * u + 1) * w) / (2 * s);
      sy[u] = ((2 * u + 1) * h) / (2 * s);
    }
    first_u.resize(w + 1);
    first_v.resize(h + 1);
    for (int32_t x = 0, u = 0; x <= w; ++x) {
      while (u < s && sx[u] < x) ++u;
      first_u[x] = u;
    }
    for (int32_t y = 0, v = 0; y <= h; ++y) {
      while (v < s && sy[v] < y) ++v;
      first_v[y] = v;
    }
  }

  // The output pixels whose sample point lies in a screen box: columns [u0, u1), rows [v0, v1).
  struct Span {
    int32_t u0 = 0, u1 = 0, v0 = 0, v1 = 0;
  };
  Span span(int32_t left, int32_t top, int32_t w, int32_t h) const {
    return {first_u[std::clamp(left, 0, width)], first_u[std::clamp(left + w, 0, width)],
            first_v[std::clamp(top, 0, height)], first_v[std::clamp(top + h, 0, height)]};
  }
  void fill(uint8_t* frame, Span b, uint8_t value) const {
    for (int32_t v = b.v0; v < b.v1; ++v)
      for (int32_t u = b.u0; u < b.u1; ++u) frame[v * size + u] = value;
  }
  // Copies a span's pixels from another frame (to undo a fill).
  void copy(uint8_t* frame, const uint8_t* from, Span b) const {
    for (int32_t v = b.v0; v < b.v1; ++v)
      for (int32_t u = b.u0; u < b.u1; ++u) frame[v * size + u] = from[v * size + u];
  }

  // Fills the output pixels whose sample point lies in the box [left, left+w) x [top, top+h).
  void fill_box(uint8_t* frame, int32_t left, int32_t top, int32_t w, int32_t h,
                uint8_t value) const {
    fill(frame, span(left, top, w, h), value);
  }
};

// The gray level of a static tile code (monsters, princess and the start are drawn on top).
inline uint8_t kong_tile_gray(uint8_t code) {
  if (code == kKongLadder) return kKongGrayLadder;
  if (code == kKongFire) return kKongGrayFire;
  if (kong_is_wall_code(code)) return kKongGrayWall;
  return kKongGrayEmpty;
}

// The static part of a layout's frame (S x S) into bg (S * S bytes). The sample columns' cells
// are divided out once per frame, not once per pixel: an unlimited level range draws a
// background at every reset.
inline void kong_background_into(const KongLayout& l, const KongSampler& s, uint8_t* bg) {
  int32_t col[256];  // obs_size is at most 256
  for (int32_t u = 0; u < s.size; ++u) col[u] = s.sx[u] / kKongCell;
  for (int32_t v = 0; v < s.size; ++v) {
    const uint8_t* codes = l.codes.data() + (s.sy[v] / kKongCell) * l.cols;
    for (int32_t u = 0; u < s.size; ++u) bg[v * s.size + u] = kong_tile_gray(codes[col[u]]);
  }
}

inline std::vector<uint8_t> kong_background(const KongLayout& l, const KongSampler& s) {
  std::vector<uint8_t> bg(static_cast<std::size_t>(s.size) * s.size);
  kong_background_into(l, s, bg.data());
  return bg;
}

// One S x S frame: background, b's alive monsters and princess, and (if with_player) the player
// box at (player_left, player_top).
inline void kong_render_gray_at(const KongLayout& l, const KongParams& p, const KongSampler& s,
                                const uint8_t* background, const KongBody& b, int32_t player_left,
                                int32_t player_top, uint8_t* frame, bool with_player = true) {
  std::memcpy(frame, background, static_cast<std::size_t>(s.size) * s.size);
  for (std::size_t k = 0; k < l.monster_cells.size(); ++k) {
    if (!((b.alive >> k) & 1u)) continue;
    const int32_t cell = l.monster_cells[k];
    s.fill_box(frame, (cell % l.cols) * kKongCell, (cell / l.cols) * kKongCell, kKongCell,
               kKongCell, kKongGrayMonster);
  }
  s.fill_box(frame, b.princess_left, b.princess_top, p.princess_w, p.princess_h, kKongGrayPrincess);
  if (with_player)
    s.fill_box(frame, player_left, player_top, p.player_w, p.player_h, kKongGrayPlayer);
}

// One S x S frame of a state: background, alive monsters, princess, player.
inline void kong_render_gray(const KongLayout& l, const KongParams& p, const KongSampler& s,
                             const uint8_t* background, const KongBody& b, uint8_t* frame) {
  kong_render_gray_at(l, p, s, background, b, kong_box_origin(b.x, p.player_w),
                      kong_box_origin(b.y, p.player_h), frame);
}

// Full-resolution RGB screen (W x H x 3) of a state, drawn for people: textured tiles and
// simple figures so that a reader can tell every thing apart.
inline void kong_render_rgb(const KongLayout& l, const KongParams& p, const KongBody& b,
                            uint8_t* rgb) {
  const int32_t w = kong_screen_width(l.cols), h = kong_screen_height(l.rows);
  using Rgb = std::array<uint8_t, 3>;
  const auto put = [&](int32_t x, int32_t y, Rgb c) {
    if (x < 0 || y < 0 || x >= w || y >= h) return;
    std::memcpy(rgb + (static_cast<std::size_t>(y) * w + x) * 3, c.data(), 3);
  };
  const auto fill = [&](int32_t left, int32_t top, int32_t bw, int32_t bh, Rgb c) {
    for (int32_t y = top; y < top + bh; ++y)
      for (int32_t x = left; x < left + bw; ++x) put(x, y, c);
  };

  // Sky, then the tiles: bricks with mortar lines, ladders with rails and rungs, flames.
  fill(0, 0, w, h, Rgb{12, 12, 40});
  for (int32_t r = 0; r < l.rows; ++r)
    for (int32_t c = 0; c < l.cols; ++c) {
      const uint8_t code = l.codes[r * l.cols + c];
      const int32_t x0 = c * kKongCell, y0 = r * kKongCell;
      if (kong_is_wall_code(code)) {
        const Rgb brick = code == kKongBoundary ? Rgb{110, 110, 120} : Rgb{170, 80, 40};
        fill(x0, y0, kKongCell, kKongCell, brick);
        fill(x0, y0 + 7, kKongCell, 1, Rgb{60, 30, 20});
        fill(x0, y0 + 14, kKongCell, 1, Rgb{60, 30, 20});
        fill(x0 + 7, y0, 1, 7, Rgb{60, 30, 20});
      } else if (code == kKongLadder) {
        fill(x0 + 2, y0, 2, kKongCell, Rgb{220, 200, 60});
        fill(x0 + 11, y0, 2, kKongCell, Rgb{220, 200, 60});
        for (int32_t k = 1; k < kKongCell; k += 5) fill(x0 + 2, y0 + k, 11, 2, Rgb{220, 200, 60});
      } else if (code == kKongFire) {
        for (int32_t y = 0; y < kKongCell; ++y) {
          const int32_t half = std::max(1, (y * 7) / kKongCell + ((x0 / kKongCell + y) % 3));
          const Rgb flame = y < 6 ? Rgb{255, 220, 40} : Rgb{240, 80, 20};
          fill(x0 + 7 - half, y0 + y, 2 * half + 1, 1, flame);
        }
      }
    }

  // Monsters: a purple body with white eyes.
  for (std::size_t k = 0; k < l.monster_cells.size(); ++k) {
    if (!((b.alive >> k) & 1u)) continue;
    const int32_t x0 = (l.monster_cells[k] % l.cols) * kKongCell;
    const int32_t y0 = (l.monster_cells[k] / l.cols) * kKongCell;
    fill(x0 + 1, y0 + 2, 13, 13, Rgb{150, 40, 200});
    fill(x0 + 3, y0 + 5, 3, 3, Rgb{255, 255, 255});
    fill(x0 + 9, y0 + 5, 3, 3, Rgb{255, 255, 255});
  }
  // Princess: a pink dress under a yellow head.
  const int32_t px = b.princess_left, py = b.princess_top;
  fill(px + 5, py, 8, 7, Rgb{250, 210, 120});
  fill(px + 2, py + 7, p.princess_w - 4, p.princess_h - 7, Rgb{255, 100, 180});
  // Player: a blue body, skin-coloured head.
  const int32_t lx = kong_box_origin(b.x, p.player_w), ty = kong_box_origin(b.y, p.player_h);
  fill(lx, ty + 5, p.player_w, p.player_h - 5, Rgb{40, 120, 255});
  fill(lx + 3, ty, p.player_w - 6, 5, Rgb{250, 200, 160});
}

}  // namespace shoal
