#include "sweep/store.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>

#include "core/error.h"
#include "io/text_file.h"

namespace shoal::sweep {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void fail_errno(const std::string& path, const std::string& what) {
  throw FileError(path + ": " + what + ": " + std::strerror(errno));
}

std::string read_all(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  if (fd < 0) fail_errno(path, "cannot open");
  std::string text;
  char buf[1 << 14];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      fail_errno(path, "cannot read");
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
  }
  ::close(fd);
  return text;
}

}  // namespace

ResultStore::ResultStore(std::string dir) : dir_(std::move(dir)) {
  std::error_code ec;
  fs::create_directories(fs::path(dir_) / "runs", ec);
  if (ec) throw FileError(dir_ + ": cannot create the sweep output folder: " + ec.message());
  const std::string lock = (fs::path(dir_) / ".lock").string();
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT, 0644);
  if (lock_fd_ < 0) fail_errno(lock, "cannot open the lock file");
  // Two sweeps writing one folder would each run the other's pending runs; refuse the second.
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    throw FileError(dir_ + ": another sweep is writing this folder (lock " + lock + ")");
  }
}

ResultStore::~ResultStore() {
  if (lock_fd_ >= 0) ::close(lock_fd_);  // releases the flock
}

std::map<std::string, nlohmann::json> ResultStore::load() const {
  std::map<std::string, nlohmann::json> records;
  for (const auto& entry : fs::directory_iterator(fs::path(dir_) / "runs")) {
    const std::string name = entry.path().filename().string();
    const std::string path = entry.path().string();
    // A temporary file is a write that a kill interrupted before its rename.
    if (name.find(kAtomicTempMarker) != std::string::npos) {
      fs::remove(entry.path());
      continue;
    }
    if (entry.path().extension() != ".json") continue;
    nlohmann::json record;
    try {
      record = nlohmann::json::parse(read_all(path));
    } catch (const nlohmann::json::parse_error& e) {
      throw FileError(path + ": not a valid run record (" + e.what() +
                      "); delete it to run that run again");
    }
    const std::string id = entry.path().stem().string();
    if (!record.is_object() || !record.contains("id") || record["id"] != id)
      throw FileError(path + ": the record's \"id\" does not match the file name " + id);
    records.emplace(id, std::move(record));
  }
  return records;
}

void ResultStore::put(const nlohmann::json& record) const {
  const std::string id = record.at("id").get<std::string>();
  write_file_atomically((fs::path(dir_) / "runs" / (id + ".json")).string(), record.dump(1) + "\n");
}

std::string ResultStore::write_results(const std::vector<SweepRun>& runs,
                                       const std::map<std::string, nlohmann::json>& records) const {
  std::string text;
  for (const auto& run : runs) {
    const auto it = records.find(run.id);
    if (it == records.end()) continue;
    nlohmann::json line = it->second;
    line["index"] = run.index;
    text += line.dump() + "\n";
  }
  const std::string path = (fs::path(dir_) / "results.jsonl").string();
  write_file_atomically(path, text);
  return path;
}

}  // namespace shoal::sweep
