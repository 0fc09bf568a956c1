#include "io/text_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <vector>

#include "core/error.h"
#include "io/mnist_files.h"

namespace shoal {
namespace {

[[noreturn]] void fail_errno(const std::string& path, const std::string& what) {
  throw FileError(path + ": " + what + ": " + std::strerror(errno));
}

void fsync_dir(const std::string& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) fail_errno(dir, "cannot open the folder");
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) fail_errno(dir, "cannot sync the folder");
}

}  // namespace

void write_file_atomically(const std::string& path, const std::string& text) {
  // The pid keeps two writers (a stale one and this one) off each other's temporary files.
  const std::string tmp = path + kAtomicTempMarker + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) fail_errno(tmp, "cannot create");
  std::size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      fail_errno(tmp, "cannot write");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    ::close(fd);
    fail_errno(tmp, "cannot sync");
  }
  ::close(fd);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail_errno(path, "cannot rename " + tmp + " to it");
  fsync_dir(std::filesystem::path(path).parent_path().string());
}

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
