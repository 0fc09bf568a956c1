#include "io/text_file.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"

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

std::string find_map_file(const std::string& name) {
  namespace fs = std::filesystem;
  if (fs::is_regular_file(name)) return name;
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("SHOAL_MAPS_DIR")) dirs.emplace_back(env);
  dirs.emplace_back(SHOAL_SOURCE_MAPS_DIR);
  dirs.emplace_back(SHOAL_INSTALL_MAPS_DIR);
  std::string tried;
  for (const auto& dir : dirs) {
    const fs::path candidate = fs::path(dir) / name;
    if (fs::is_regular_file(candidate)) return candidate.string();
    tried += " " + candidate.string();
  }
  throw FileError(name + ": map file not found; tried" + tried +
                  " (set SHOAL_MAPS_DIR or give a path)");
}

}  // namespace shoal
