// The cell probe of a Monster Kong env (BatchEnv::probe_cells): what the policy pictures of the
// A3C reports (action heat maps) show, without the learner knowing the env's state.
#include "envs/monster_kong/env.h"

namespace shoal {
namespace {

// The tile colours of a probe picture: walls blue, ladders green, fire orange, monsters magenta,
// everything else (princess, empty) cyan.
void tile_colour(uint8_t code, uint8_t* rgb) {
  const auto set = [&](uint8_t r, uint8_t g, uint8_t b) { rgb[0] = r, rgb[1] = g, rgb[2] = b; };
  if (kong_is_wall_code(code))
    set(40, 60, 160);
  else if (code == kKongLadder)
    set(40, 160, 60);
  else if (code == kKongFire)
    set(255, 120, 0);
  else if (code == kKongMonster)
    set(200, 0, 200);
  else
    set(0, 200, 220);
}

}  // namespace

void kong_probe_cells(const MonsterKongModel& m, const MonsterKongState& s, int64_t i,
                      CellProbe& out) {
  const int32_t layout = s.layout[i];
  const KongLayout& l = m.layouts[layout];
  const auto cells = static_cast<std::size_t>(l.rows) * l.cols;
  out.standable.assign(cells, 0);
  out.observations.assign(cells * s.row_bytes, std::byte{0});
  out.tile_rgb.assign(cells * 3, 0);
  const std::size_t monsters = l.monster_cells.size();
  KongBody b;
  b.alive = monsters >= 32 ? ~0u : (1u << monsters) - 1u;
  b.princess_left =
      kong_box_origin(kong_cell_centre(l.princess_cell % l.cols), m.params.princess_w);
  b.princess_top = kong_box_origin(kong_cell_centre(l.princess_cell / l.cols), m.params.princess_h);
  for (std::size_t c = 0; c < cells; ++c) {
    const uint8_t code = l.codes[c];
    tile_colour(code, &out.tile_rgb[3 * c]);
    if (code != kKongEmpty && code != kKongPlayer) continue;
    out.standable[c] = 1;
    b.x = kong_cell_centre(static_cast<int32_t>(c) % l.cols);
    b.y = kong_cell_centre(static_cast<int32_t>(c) / l.cols);
    kong_write_full_obs(m, l, layout, b,
                        reinterpret_cast<uint8_t*>(out.observations.data() + c * s.row_bytes));
  }
}

}  // namespace shoal
