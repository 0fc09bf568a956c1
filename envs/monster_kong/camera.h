#pragma once
// The player camera of the pixel observation (config "camera": "player"): each frame shows a
// window twice the screen's width and height centred on the player, so that the whole map is in
// view wherever the player stands and a thing's place in the frame says where it is from the
// player ("a ladder two cells to my right") rather than where it is on one level. What lies
// off the map reads as wall. The window is sampled like the whole-screen frame (KongSampler
// over a 2W x 2H window), so at the same obs_size a cell covers half as many output pixels; any
// obs_size of at least 2W / 15 keeps every cell-sized box on at least one sample.
//
// Every frame of the stack is centred where the player was when it was drawn: the player stays
// in the middle and the level moves past. The background depends on the player's position, so
// it is sampled afresh for each frame (about S^2 table lookups) instead of copied from a
// per-layout picture as the whole-screen frame is.

#include <algorithm>
#include <cstdint>
#include <cstring>

#include "envs/monster_kong/kernel.h"
#include "envs/monster_kong/render.h"

namespace shoal {

// The sampler of the player camera over an R x C map's screen: S x S samples of a 2W x 2H window.
inline KongSampler kong_camera_sampler(int32_t size, int32_t rows, int32_t cols) {
  return KongSampler(size, 2 * kong_screen_width(cols), 2 * kong_screen_height(rows));
}

// The screen coordinates of the window's top-left corner when the player box is at
// (player_left, player_top): the window's centre is the box's centre.
struct KongCameraOrigin {
  int32_t x = 0, y = 0;
};
inline KongCameraOrigin kong_camera_origin(const KongLayout& l, const KongParams& p,
                                           int32_t player_left, int32_t player_top) {
  return {player_left + p.player_w / 2 - kong_screen_width(l.cols),
          player_top + p.player_h / 2 - kong_screen_height(l.rows)};
}

// One S x S player-camera frame: the tiles under the window, b's monsters alive in `alive`,
// the princess, and the player box at (player_left, player_top) (which also places the window).
inline void kong_render_camera(const KongLayout& l, const KongParams& p, const KongSampler& s,
                               const KongBody& b, uint32_t alive, int32_t player_left,
                               int32_t player_top, uint8_t* frame) {
  const KongCameraOrigin o = kong_camera_origin(l, p, player_left, player_top);
  const int32_t sw = kong_screen_width(l.cols), sh = kong_screen_height(l.rows);
  // The map column under each output column (-1 off the screen), once per frame.
  int32_t col[256];  // obs_size is at most 256
  for (int32_t u = 0; u < s.size; ++u) {
    const int32_t x = o.x + s.sx[u];
    col[u] = x >= 0 && x < sw ? x / kKongCell : -1;
  }
  for (int32_t v = 0; v < s.size; ++v) {
    uint8_t* line = frame + static_cast<std::size_t>(v) * s.size;
    const int32_t y = o.y + s.sy[v];
    if (y < 0 || y >= sh) {
      std::memset(line, kKongGrayWall, static_cast<std::size_t>(s.size));
      continue;
    }
    const uint8_t* codes = l.codes.data() + (y / kKongCell) * l.cols;
    for (int32_t u = 0; u < s.size; ++u)
      line[u] = col[u] < 0 ? kKongGrayWall : kong_tile_gray(codes[col[u]]);
  }
  // The boxes in window coordinates; the sampler clips them to the window.
  for (std::size_t k = 0; k < l.monster_cells.size(); ++k) {
    if (!((alive >> k) & 1u)) continue;
    const int32_t cell = l.monster_cells[k];
    s.fill_box(frame, (cell % l.cols) * kKongCell - o.x, (cell / l.cols) * kKongCell - o.y,
               kKongCell, kKongCell, kKongGrayMonster);
  }
  s.fill_box(frame, b.princess_left - o.x, b.princess_top - o.y, p.princess_w, p.princess_h,
             kKongGrayPrincess);
  s.fill_box(frame, player_left - o.x, player_top - o.y, p.player_w, p.player_h, kKongGrayPlayer);
}

}  // namespace shoal
