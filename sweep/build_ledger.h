#pragma once
// Which builds trained a run. A run killed mid-way resumes from its resume file when the sweep
// is started again, and that may be another binary: a newer commit continuing a store, or a
// fresh clone on another machine. Its record names the last build in `timing.commit`, yet the
// first steps were trained by another, whose arithmetic may differ; nothing in the record would
// say so. The ledger, <out>/artifacts/<run id>/builds.txt, lists each build that started the
// run, one commit a line in order, for as long as the run is unfinished; execute_run (sweep.h)
// puts the list into a record trained by more than one build and marks it (mark_determinism).

#include <filesystem>
#include <string>
#include <vector>

namespace shoal::sweep {

inline constexpr const char* kBuildLedgerName = "builds.txt";

// Adds `commit` to the ledger in `run_dir` (created with its folders if absent) unless it is
// already the last entry, and returns the builds that have started the run in the order they
// did, one started twice in a row listed once (so the last is `commit`). FileError naming the path
// when the ledger cannot be read or written, or holds a line that is not a commit description
// (empty lines are skipped).
std::vector<std::string> enter_build_ledger(const std::filesystem::path& run_dir,
                                            const std::string& commit);

// Removes the ledger of a finished run, and `run_dir` itself if that is left empty and the run
// made it (`made_dir`), so that kinds which keep no files leave no folders behind.
void close_build_ledger(const std::filesystem::path& run_dir, bool made_dir);

}  // namespace shoal::sweep
