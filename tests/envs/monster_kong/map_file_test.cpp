// Monster Kong map files: parsing and the errors of malformed maps (file, line, column).
#include "envs/monster_kong/map_file.h"

#include <gtest/gtest.h>

#include "core/error.h"
#include "test_util.h"

namespace shoal {
namespace {

using testing::error_message;
using testing::write_temp_file;

constexpr const char* kSmall =
    "# a comment line\n"
    "9,9,9,9,9\n"
    "9,0,0,20,9\n"
    "\n"
    "9,21,12,11,9\n"
    "9,1,2,4,9\n";

TEST(KongMap, ParsesCodesRowsAndLines) {
  const KongMap m = load_kong_map(write_temp_file("small.csv", kSmall));
  EXPECT_EQ(m.rows, 4);
  EXPECT_EQ(m.cols, 5);
  EXPECT_EQ(m.at(1, 3), kKongPrincess);
  EXPECT_EQ(m.at(2, 1), kKongPlayer);
  EXPECT_EQ(m.at(2, 2), kKongFire);
  EXPECT_EQ(m.at(3, 3), 4);
  EXPECT_EQ(m.line, (std::vector<int32_t>{2, 3, 5, 6}));
  EXPECT_EQ(m.cells_of(kKongMonster), std::vector<int32_t>{13});
  EXPECT_TRUE(kong_is_wall_code(9) && kong_is_wall_code(5) && !kong_is_wall_code(2));
}

TEST(KongMap, RaggedRowNamesLineAndCounts) {
  const auto msg =
      error_message<FileError>([] { parse_kong_map("9,9,9\n9,21,20,0\n9,9,9\n", "ragged.csv"); });
  EXPECT_NE(msg.find("ragged.csv:2:1:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("has 4 cells, expected 3"), std::string::npos) << msg;
}

TEST(KongMap, UnknownCodeNamesRowColumnAndValue) {
  const auto msg =
      error_message<FileError>([] { parse_kong_map("9,9,9\n9,21,3\n9,20,9\n", "bad.csv"); });
  // Line 2, character column 6, map row 1, map column 2.
  EXPECT_NE(msg.find("bad.csv:2:6:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("map row 1, column 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("unknown cell code 3"), std::string::npos) << msg;
}

TEST(KongMap, NonIntegerFieldIsAnError) {
  const auto msg = error_message<FileError>([] { parse_kong_map("9,x,9\n9,21,20\n", "text.csv"); });
  EXPECT_NE(msg.find("text.csv:1:3:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("'x' is not an integer"), std::string::npos) << msg;
  EXPECT_NE(error_message<FileError>([] {
              parse_kong_map("9,,9\n9,21,20\n", "e.csv");
            }).find("e.csv:1:3:"),
            std::string::npos);
}

TEST(KongMap, MissingOrDuplicateStartAndPrincess) {
  EXPECT_NE(error_message<FileError>([] {
              parse_kong_map("9,20,9\n", "a.csv");
            }).find("a.csv: the map has no player start (code 21)"),
            std::string::npos);
  EXPECT_NE(error_message<FileError>([] {
              parse_kong_map("9,21,9\n", "b.csv");
            }).find("b.csv: the map has no princess (code 20)"),
            std::string::npos);
  const auto msg = error_message<FileError>([] { parse_kong_map("21,20,0\n0,21,0\n", "c.csv"); });
  EXPECT_NE(msg.find("c.csv:2:3: (map row 1, column 1) a second player start"), std::string::npos)
      << msg;
}

TEST(KongMap, PlayerStartInsideAWall) {
  // A 15 x 15 player fits its cell exactly; a 17-px wide one pokes into the wall beside it.
  const char* text = "0,0,0\n1,21,20\n1,1,1\n";
  EXPECT_NO_THROW(parse_kong_map(text, "fits.csv"));
  const auto msg = error_message<FileError>([&] {
    parse_kong_map(text, "wide.csv", KongMapCheck{17, 15});
  });
  EXPECT_NE(msg.find("wide.csv:2:3: (map row 1, column 1) the player start lies inside the wall "
                     "at map row 1, column 0"),
            std::string::npos)
      << msg;
}

TEST(KongMap, MissingFileNamesThePath) {
  EXPECT_NE(error_message<FileError>([] {
              load_kong_map("/nonexistent/kong.csv");
            }).find("/nonexistent/kong.csv"),
            std::string::npos);
}

}  // namespace
}  // namespace shoal
