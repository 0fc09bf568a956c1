#include "envs/monster_kong/map_file.h"

#include <sstream>

#include "core/error.h"
#include "io/text_file.h"

namespace shoal {
namespace {

constexpr int32_t kCell = 15;

std::string where(const std::string& source, int32_t line, int32_t col) {
  return source + ":" + std::to_string(line) + ":" + std::to_string(col) + ": ";
}

bool known_code(long v) {
  return v == kKongEmpty || v == kKongWall || v == kKongLadder ||
         (v >= kKongWall4 && v <= kKongWall7) || v == kKongBoundary || v == kKongMonster ||
         v == kKongFire || v == kKongPrincess || v == kKongPlayer;
}

// The map row/column of a cell in words, after the file position.
std::string cell_words(int32_t r, int32_t c) {
  return "(map row " + std::to_string(r) + ", column " + std::to_string(c) + ") ";
}

}  // namespace

std::vector<int32_t> KongMap::cells_of(uint8_t code) const {
  std::vector<int32_t> out;
  for (int32_t i = 0; i < rows * cols; ++i)
    if (codes[i] == code) out.push_back(i);
  return out;
}

namespace {

// One field of a row, trimmed: an integer, and a known cell code. (line, col) is its place in the
// file, (r, c) its map cell, for the messages.
uint8_t parse_cell(std::string field, const std::string& source, int32_t line, int32_t col,
                   int32_t r, int32_t c) {
  const auto a = field.find_first_not_of(" \t");
  const auto b = field.find_last_not_of(" \t");
  field = a == std::string::npos ? "" : field.substr(a, b - a + 1);
  std::size_t used = 0;
  long v = -1;
  try {
    v = std::stol(field, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (field.empty() || used != field.size())
    throw FileError(where(source, line, col) + cell_words(r, c) + "'" + field +
                    "' is not an integer cell code");
  if (!known_code(v))
    throw FileError(where(source, line, col) + cell_words(r, c) + "unknown cell code " +
                    std::to_string(v) +
                    "; expected one of 0 1 2 4 5 6 7 9 11 12 20 21 (docs/monster_kong.md)");
  return static_cast<uint8_t>(v);
}

// Rows: comma-separated integers, all rows of one width. char_col gets the field start column
// (1-based) of every cell, for later messages.
void parse_rows(std::string_view text, KongMap& map, std::vector<int32_t>& char_col) {
  std::istringstream in{std::string(text)};
  std::string row;
  for (int32_t line = 1; std::getline(in, row); ++line) {
    if (!row.empty() && row.back() == '\r') row.pop_back();
    const auto first = row.find_first_not_of(" \t");
    if (first == std::string::npos || row[first] == '#') continue;
    int32_t fields = 0;
    std::size_t pos = 0;
    while (true) {
      const std::size_t comma = row.find(',', pos);
      const std::size_t end = comma == std::string::npos ? row.size() : comma;
      const int32_t col = static_cast<int32_t>(pos) + 1;
      map.codes.push_back(
          parse_cell(row.substr(pos, end - pos), map.source, line, col, map.rows, fields));
      char_col.push_back(col);
      ++fields;
      if (comma == std::string::npos) break;
      pos = comma + 1;
    }
    if (map.rows > 0 && fields != map.cols)
      throw FileError(where(map.source, line, 1) + "map row " + std::to_string(map.rows) + " has " +
                      std::to_string(fields) + " cells, expected " + std::to_string(map.cols) +
                      " like the first row");
    map.cols = fields;
    map.line.push_back(line);
    ++map.rows;
  }
  if (map.rows == 0) throw FileError(map.source + ": the map has no rows");
}

// Exactly one player start and one princess, and a spawn box (centre of the start cell,
// truncated, as the physics does) that overlaps no wall, or the player would start stuck.
void check_start(const KongMap& map, const std::vector<int32_t>& char_col,
                 const KongMapCheck& check) {
  const std::string& source = map.source;
  const auto fail_at = [&](int32_t cell, const std::string& what) {
    const int32_t r = cell / map.cols, c = cell % map.cols;
    return FileError(where(source, map.line[r], char_col[cell]) + cell_words(r, c) + what);
  };
  const auto players = map.cells_of(kKongPlayer);
  const auto princesses = map.cells_of(kKongPrincess);
  if (players.empty()) throw FileError(source + ": the map has no player start (code 21)");
  if (princesses.empty()) throw FileError(source + ": the map has no princess (code 20)");
  if (players.size() > 1) throw fail_at(players[1], "a second player start (code 21)");
  if (princesses.size() > 1) throw fail_at(princesses[1], "a second princess (code 20)");

  const int32_t p = players[0];
  const int32_t cx = (p % map.cols) * kCell + kCell / 2, cy = (p / map.cols) * kCell + kCell / 2;
  const int32_t left = cx - check.player_width / 2, top = cy - check.player_height / 2;
  for (int32_t r = 0; r < map.rows; ++r)
    for (int32_t c = 0; c < map.cols; ++c) {
      if (!kong_is_wall_code(map.at(r, c))) continue;
      const bool overlap = left < (c + 1) * kCell && c * kCell < left + check.player_width &&
                           top < (r + 1) * kCell && r * kCell < top + check.player_height;
      if (overlap)
        throw fail_at(p, "the player start lies inside the wall at map row " + std::to_string(r) +
                             ", column " + std::to_string(c) + " (a " +
                             std::to_string(check.player_width) + "x" +
                             std::to_string(check.player_height) + " player box)");
    }
}

}  // namespace

KongMap parse_kong_map(std::string_view text, const std::string& source,
                       const KongMapCheck& check) {
  KongMap map;
  map.source = source;
  std::vector<int32_t> char_col;
  parse_rows(text, map, char_col);
  check_start(map, char_col, check);
  return map;
}

KongMap load_kong_map(const std::string& path, const KongMapCheck& check) {
  return parse_kong_map(read_text_file(path), path, check);
}

std::string format_kong_map(const KongMap& map, const std::string& comment) {
  std::string out;
  std::size_t from = 0;
  while (from <= comment.size() && !comment.empty()) {
    const std::size_t end = std::min(comment.find('\n', from), comment.size());
    out += "# " + comment.substr(from, end - from) + "\n";
    from = end + 1;
  }
  for (int32_t r = 0; r < map.rows; ++r) {
    for (int32_t c = 0; c < map.cols; ++c) {
      if (c > 0) out += ',';
      out += std::to_string(map.at(r, c));
    }
    out += '\n';
  }
  return out;
}

}  // namespace shoal
