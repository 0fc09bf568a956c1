#include "io/text_file.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "io/mnist_files.h"

namespace shoal {

std::string read_text_file(const std::string& path) {
  // A folder opens as a stream on Linux and fails only on the first read.
  if (std::filesystem::is_directory(path))
    throw FileError(path + ": is a directory; expected a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw FileError(path + ": cannot open file for reading");
  std::ostringstream out;
  out << in.rdbuf();
  return out.str();
}

// The search order of io/text_file.h, with the registered package's maps/ (installed_data_dir()
// of io/mnist_files.h: an installed CMake package's share/shoal, or the Python package's own
// folder) right after $SHOAL_MAPS_DIR.
std::string find_map_file(const std::string& name) {
  namespace fs = std::filesystem;
  if (fs::is_regular_file(name)) return name;
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("SHOAL_MAPS_DIR")) dirs.emplace_back(env);
  // A registered package's own maps (an installed CMake package, or the Python package with
  // the maps inside it) come before the compiled-in places: the source tree a wheel was built
  // from may be gone, or hold another version's maps.
  if (!installed_data_dir().empty()) dirs.push_back(installed_data_dir() + "/maps");
  dirs.emplace_back(SHOAL_SOURCE_MAPS_DIR);
  dirs.emplace_back(SHOAL_INSTALL_MAPS_DIR);
  std::string tried;
  for (const auto& dir : dirs) {
    const fs::path candidate = fs::path(dir) / name;
    if (fs::is_regular_file(candidate)) return candidate.string();
    // Appended in two parts: `" " + string` trips gcc 12's false -Wrestrict here.
    tried += ' ';
    tried += candidate.string();
  }
  throw FileError(name + ": map file not found; tried" + tried +
                  " (set SHOAL_MAPS_DIR or give a path)");
}

}  // namespace shoal
