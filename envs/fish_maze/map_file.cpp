#include "envs/fish_maze/map_file.h"

#include <deque>
#include <fstream>
#include <sstream>

#include "core/error.h"
#include "io/text_file.h"

namespace shoal {
namespace {

constexpr int kDr[4] = {-1, 0, 1, 0};
constexpr int kDc[4] = {0, 1, 0, -1};

std::string where(const std::string& source, int32_t line, int32_t col) {
  return source + ":" + std::to_string(line) + ":" + std::to_string(col) + ": ";
}

MazeCell cell_of(char ch, bool& ok) {
  ok = true;
  switch (ch) {
    case '#':
      return MazeCell::Wall;
    case '.':
      return MazeCell::Open;
    case 'S':
      return MazeCell::Start;
    case 'G':
      return MazeCell::Goal;
    case 'D':
      return MazeCell::DeadEnd;
    default:
      ok = false;
      return MazeCell::Wall;
  }
}

}  // namespace

std::vector<int32_t> MazeMap::cells_of(MazeCell kind) const {
  std::vector<int32_t> out;
  for (int32_t i = 0; i < num_cells(); ++i)
    if (cells[i] == kind) out.push_back(i);
  return out;
}

int32_t MazeMap::neighbour(int32_t cell, int action) const {
  const int32_t r = cell / cols + kDr[action], c = cell % cols + kDc[action];
  if (r < 0 || r >= rows || c < 0 || c >= cols || at(r, c) == MazeCell::Wall) return cell;
  return r * cols + c;
}

MazeMap parse_maze_map(std::string_view text, const std::string& source) {
  MazeMap map;
  map.source = source;

  // Rows: every non-comment, non-blank line, all of one width.
  std::istringstream in{std::string(text)};
  std::string row;
  for (int32_t line = 1; std::getline(in, row); ++line) {
    if (!row.empty() && row.back() == '\r') row.pop_back();
    if (row.empty() || row[0] == ';') continue;
    if (map.rows > 0 && static_cast<int32_t>(row.size()) != map.cols)
      throw FileError(where(source, line, static_cast<int32_t>(row.size()) + 1) + "row has " +
                      std::to_string(row.size()) + " cells, expected " + std::to_string(map.cols) +
                      " like the first row");
    map.cols = static_cast<int32_t>(row.size());
    for (int32_t c = 0; c < map.cols; ++c) {
      bool ok;
      map.cells.push_back(cell_of(row[c], ok));
      if (!ok)
        throw FileError(where(source, line, c + 1) + "unknown symbol '" + std::string(1, row[c]) +
                        "', expected one of # . S G D");
    }
    map.line.push_back(line);
    ++map.rows;
  }
  if (map.rows == 0) throw FileError(source + ": the map has no rows");

  // Semantic checks: starts and a goal exist, every start reaches a goal, and no dead-end
  // entrance lies on a shortest path (it would count correct runs as errors).
  const auto starts = map.cells_of(MazeCell::Start);
  const auto goals = map.cells_of(MazeCell::Goal);
  if (starts.empty()) throw FileError(source + ": the map has no start cell 'S'");
  if (goals.empty()) throw FileError(source + ": the map has no goal cell 'G'");
  const auto to_goal = maze_distances(map, goals);
  for (int32_t s : starts)
    if (to_goal[s] < 0)
      throw FileError(where(source, map.line[s / map.cols], s % map.cols + 1) +
                      "no goal is reachable from this start cell");
  const auto main_path = maze_main_path(map);
  for (int32_t d : map.cells_of(MazeCell::DeadEnd))
    if (main_path[d])
      throw FileError(where(source, map.line[d / map.cols], d % map.cols + 1) +
                      "dead-end entrance 'D' lies on a shortest path to the goal");
  return map;
}

MazeMap load_maze_map(const std::string& path) {
  return parse_maze_map(read_text_file(path), path);
}

std::vector<int32_t> maze_distances(const MazeMap& map, const std::vector<int32_t>& sources) {
  std::vector<int32_t> dist(map.num_cells(), -1);
  std::deque<int32_t> queue;
  for (int32_t s : sources) {
    dist[s] = 0;
    queue.push_back(s);
  }
  while (!queue.empty()) {
    const int32_t cell = queue.front();
    queue.pop_front();
    for (int a = 0; a < 4; ++a) {
      const int32_t next = map.neighbour(cell, a);
      if (dist[next] < 0) {
        dist[next] = dist[cell] + 1;
        queue.push_back(next);
      }
    }
  }
  return dist;
}

std::vector<uint8_t> maze_main_path(const MazeMap& map) {
  const auto to_goal = maze_distances(map, map.cells_of(MazeCell::Goal));
  std::vector<uint8_t> on_path(map.num_cells(), 0);
  for (int32_t s : map.cells_of(MazeCell::Start)) {
    if (to_goal[s] < 0) continue;
    const auto from_start = maze_distances(map, {s});
    for (int32_t i = 0; i < map.num_cells(); ++i)
      if (from_start[i] >= 0 && to_goal[i] >= 0 && from_start[i] + to_goal[i] == to_goal[s])
        on_path[i] = 1;
  }
  return on_path;
}

}  // namespace shoal
