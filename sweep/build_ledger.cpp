#include "sweep/build_ledger.h"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "core/error.h"
#include "io/text_file.h"

namespace shoal::sweep {
namespace fs = std::filesystem;

namespace {

// `git describe --always --dirty` gives letters, digits, '-', '.', '_' and '/' (tags): a line
// with anything else is not one, most likely a ledger written over by something else.
bool looks_like_commit(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) {
    return std::isalnum(c) || c == '-' || c == '.' || c == '_' || c == '/';
  });
}

}  // namespace

std::vector<std::string> enter_build_ledger(const fs::path& run_dir, const std::string& commit) {
  const fs::path path = run_dir / kBuildLedgerName;
  std::vector<std::string> entries;
  std::error_code ec;
  if (fs::exists(path, ec)) {
    std::istringstream in(read_text_file(path.string()));
    int line_no = 0;
    for (std::string line; std::getline(in, line);) {
      ++line_no;
      if (line.empty()) continue;
      if (!looks_like_commit(line))
        throw FileError(path.string() + ":" + std::to_string(line_no) + ": '" + line +
                        "' is not a build's commit description (the ledger lists one a line)");
      entries.push_back(line);
    }
  }
  if (entries.empty() || entries.back() != commit) {
    entries.push_back(commit);
    fs::create_directories(run_dir, ec);
    if (ec)
      throw FileError("cannot create the run folder " + run_dir.string() + ": " + ec.message());
    std::string text;
    for (const auto& e : entries) text += e + "\n";
    write_file_atomically(path.string(), text);
  }
  return entries;
}

void close_build_ledger(const fs::path& run_dir, bool made_dir) {
  std::error_code ec;
  fs::remove(run_dir / kBuildLedgerName, ec);
  if (made_dir && fs::is_empty(run_dir, ec) && !ec) fs::remove(run_dir, ec);
}

}  // namespace shoal::sweep
