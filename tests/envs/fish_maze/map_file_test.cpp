#include "envs/fish_maze/map_file.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "core/error.h"
#include "io/text_file.h"
#include "test_util.h"

namespace shoal {
namespace {

using shoal::testing::error_message;
using ::testing::HasSubstr;

std::string parse_error(const std::string& text) {
  return error_message<FileError>([&] { parse_maze_map(text, "m.txt"); });
}

// The shipped guppy maze has the SPEC's shape: 10x10, four starts, one goal, and six
// junctions on the main path, each next to exactly one dead-end entrance.
TEST(MazeMap, ShippedGuppyMazeHasSixJunctions) {
  const auto map = load_maze_map(find_map_file("fish_maze.txt"));
  EXPECT_EQ(map.rows, 10);
  EXPECT_EQ(map.cols, 10);
  EXPECT_EQ(map.cells_of(MazeCell::Start).size(), 4u);
  EXPECT_EQ(map.cells_of(MazeCell::Goal).size(), 1u);
  const auto dead_ends = map.cells_of(MazeCell::DeadEnd);
  ASSERT_EQ(dead_ends.size(), 6u);
  const auto main_path = maze_main_path(map);
  for (int32_t d : dead_ends) {
    int junctions = 0;
    for (int a = 0; a < 4; ++a) {
      const int32_t n = map.neighbour(d, a);
      if (n != d) {
        EXPECT_TRUE(main_path[n]) << "dead end " << d << " opens onto a side corridor";
        ++junctions;
      }
    }
    EXPECT_EQ(junctions, 1) << "a dead-end arm is one cell with one opening";
  }
  // Every start reaches the goal; the closest in 15 moves.
  const auto dist = maze_distances(map, map.cells_of(MazeCell::Goal));
  int32_t best = 1 << 30;
  for (int32_t s : map.cells_of(MazeCell::Start)) best = std::min(best, dist[s]);
  EXPECT_EQ(best, 15);
}

TEST(MazeMap, NeighbourStopsAtWallsAndEdges) {
  const auto map = parse_maze_map("S.\n#G\n", "m");
  EXPECT_EQ(map.neighbour(0, 0), 0);  // north edge
  EXPECT_EQ(map.neighbour(0, 1), 1);  // east open
  EXPECT_EQ(map.neighbour(0, 2), 0);  // south wall
  EXPECT_EQ(map.neighbour(1, 2), 3);  // south to goal
}

TEST(MazeMap, CommentsAndCarriageReturnsAreIgnored) {
  const auto map = parse_maze_map("; a comment\r\nSG\r\n", "m");
  EXPECT_EQ(map.rows, 1);
  EXPECT_EQ(map.line[0], 2);
}

TEST(MazeMap, RaggedRowNamesFileLineAndColumn) {
  EXPECT_THAT(parse_error("S.G\n..\n"), HasSubstr("m.txt:2:3: row has 2 cells, expected 3"));
}

TEST(MazeMap, UnknownSymbolNamesIt) {
  EXPECT_THAT(parse_error("; c\nS.x.G\n"), HasSubstr("m.txt:2:3: unknown symbol 'x'"));
}

TEST(MazeMap, MissingStartOrGoal) {
  EXPECT_THAT(parse_error("..G\n"), HasSubstr("no start cell 'S'"));
  EXPECT_THAT(parse_error("S..\n"), HasSubstr("no goal cell 'G'"));
  EXPECT_THAT(parse_error(""), HasSubstr("no rows"));
}

TEST(MazeMap, UnreachableGoalNamesTheStart) {
  EXPECT_THAT(parse_error("G#.\n##S\n"), HasSubstr("m.txt:2:3: no goal is reachable"));
}

TEST(MazeMap, DeadEndOnTheMainPathIsRejected) {
  EXPECT_THAT(parse_error("SDG\n"), HasSubstr("m.txt:1:2: dead-end entrance 'D' lies on"));
}

TEST(MazeMap, MissingFileNamesPath) {
  EXPECT_THAT(error_message<FileError>([] { load_maze_map("/nonexistent/maze.txt"); }),
              HasSubstr("/nonexistent/maze.txt: cannot open"));
  EXPECT_THAT(error_message<FileError>([] { find_map_file("no_such_map.txt"); }),
              HasSubstr("no_such_map.txt: map file not found"));
}

}  // namespace
}  // namespace shoal
