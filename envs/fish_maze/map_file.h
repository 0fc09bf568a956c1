#pragma once
// Text maze maps for the fish maze.
//
// Format: one line per row, one character per cell; lines starting with ';' are comments.
//   '#' wall   '.' open   'S' start state   'G' goal   'D' entrance of a dead-end arm
// The border is not implied: a map must be closed by walls where the fish must not leave
// (moving off the grid counts as moving into a wall).

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace shoal {

enum class MazeCell : uint8_t { Wall, Open, Start, Goal, DeadEnd };

inline constexpr int kMazeMoves = 4;  // N, E, S, W: the actions of FishMaze-v0

struct MazeMap {
  std::string source;  // file name (or a label) for error messages
  int32_t rows = 0, cols = 0;
  std::vector<MazeCell> cells;  // (rows x cols), row-major
  std::vector<int32_t> line;    // (rows) line number of each row in the source

  MazeCell at(int32_t r, int32_t c) const { return cells[r * cols + c]; }
  int32_t num_cells() const { return rows * cols; }
  std::vector<int32_t> cells_of(MazeCell kind) const;
  // Index reached from cell by action (0 N, 1 E, 2 S, 3 W); walls and the grid edge block.
  int32_t neighbour(int32_t cell, int action) const;
};

// Parses and validates a map. Throws FileError naming source, line and column on ragged rows,
// unknown symbols, a missing start or goal, a goal no start can reach, or a dead-end entrance
// that lies on a shortest path to the goal.
MazeMap parse_maze_map(std::string_view text, const std::string& source);
MazeMap load_maze_map(const std::string& path);

// Breadth-first distances (in moves) from the given cells; -1 where unreachable.
std::vector<int32_t> maze_distances(const MazeMap& map, const std::vector<int32_t>& sources);

// Cells on some shortest path from any start to the nearest goal.
std::vector<uint8_t> maze_main_path(const MazeMap& map);

}  // namespace shoal
