// libFuzzer target: the fish-maze map parser (envs/fish_maze/map_file). Any bytes must either parse
// into a map whose tables are consistent or throw FileError; a map it accepts must build a
// FishMaze-v0 batch that resets and steps.
#include <cstddef>
#include <cstdint>

#include "batch_envs/registry.h"
#include "core/error.h"
#include "envs/fish_maze/map_file.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace shoal;
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  MazeMap map;
  try {
    map = parse_maze_map(text, "fuzz");
  } catch (const FileError&) {
    return 0;
  }
  SHOAL_FUZZ_CHECK(map.rows > 0 && map.cols > 0);
  SHOAL_FUZZ_CHECK(map.cells.size() == static_cast<std::size_t>(map.rows) * map.cols);
  SHOAL_FUZZ_CHECK(map.line.size() == static_cast<std::size_t>(map.rows));
  const std::string path = fuzz::scratch_path("maze.txt");
  fuzz::write_file(path, text);
  try {
    MakeOptions options;
    options.num_envs = 3;
    options.config = {{"map", path}};
    auto env = make_env("FishMaze-v0", options);
    fuzz::exercise(*env, 12);
  } catch (const FileError&) {
    // The env's own limits (e.g. its cell count) are clear errors too.
  }
  return 0;
}
