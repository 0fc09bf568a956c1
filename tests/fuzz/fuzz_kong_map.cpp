// libFuzzer target: the Monster Kong map parser (envs/monster_kong/map_file). The first two bytes
// pick the player box the start is checked against; the rest is the map text. Any bytes must either
// parse into a consistent map or throw FileError; a map it accepts must build a MonsterKong-v0
// batch (grid and pixel observations) that resets and steps.
#include <cstddef>
#include <cstdint>

#include "batch_envs/registry.h"
#include "core/error.h"
#include "envs/monster_kong/map_file.h"
#include "fuzz_util.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, std::size_t size) {
  using namespace shoal;
  if (size < 2) return 0;
  KongMapCheck check;
  check.player_width = 1 + data[0] % 60;
  check.player_height = 1 + data[1] % 60;
  const std::string_view text(reinterpret_cast<const char*>(data + 2), size - 2);
  KongMap map;
  try {
    map = parse_kong_map(text, "fuzz", check);
  } catch (const FileError&) {
    return 0;
  }
  SHOAL_FUZZ_CHECK(map.rows > 0 && map.cols > 0);
  SHOAL_FUZZ_CHECK(map.codes.size() == static_cast<std::size_t>(map.rows) * map.cols);
  SHOAL_FUZZ_CHECK(map.cells_of(kKongPlayer).size() == 1);
  const std::string path = fuzz::scratch_path("kong.txt");
  fuzz::write_file(path, text);
  for (const char* obs : {"grid", "pixels"}) {
    try {
      MakeOptions options;
      options.num_envs = 2;
      options.config = {{"maps", {path}},
                        {"obs", obs},
                        {"player_width", check.player_width},
                        {"player_height", check.player_height}};
      auto env = make_env("MonsterKong-v0", options);
      fuzz::exercise(*env, 10);
    } catch (const FileError&) {
    } catch (const ConfigError&) {
    }
  }
  return 0;
}
