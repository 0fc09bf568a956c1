#pragma once
// Monster Kong map files (docs/monster_kong.md): a grid of comma-separated integer cell codes, one
// map row per text line. Blank lines and lines starting with '#' are skipped. Any size is allowed;
// the reference maps are 16 x 16.

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "envs/monster_kong/codes.h"

namespace shoal {

struct KongMap {
  std::string source;  // file name (or a label) for error messages
  int32_t rows = 0, cols = 0;
  std::vector<uint8_t> codes;  // (rows x cols) row-major cell codes
  std::vector<int32_t> line;   // (rows) source line of each map row

  uint8_t at(int32_t r, int32_t c) const { return codes[r * cols + c]; }
  // Cell indices holding a code, in row-major order.
  std::vector<int32_t> cells_of(uint8_t code) const;
};

// What the parser checks the player start against: the size of the player's collision box
// when it spawns at the centre of its start cell (the env passes its configured size).
struct KongMapCheck {
  int32_t player_width = 15, player_height = 15;
};

// Parses and validates a map. Throws FileError naming source:line:column (and the map row and
// column) on a non-integer field, ragged rows, an unknown code, no or several player starts, no
// or several princesses, or a player start whose spawn box overlaps a wall.
KongMap parse_kong_map(std::string_view text, const std::string& source,
                       const KongMapCheck& check = {});
KongMap load_kong_map(const std::string& path, const KongMapCheck& check = {});

// The map file text of a map: '#' comment lines (each line of `comment`), then one line of
// comma-separated codes per row. parse_kong_map of the text gives the same codes back.
std::string format_kong_map(const KongMap& map, const std::string& comment);

}  // namespace shoal
