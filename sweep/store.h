#pragma once
// The resumable result store of a sweep: one file per finished run, written atomically.
//
// Layout of the output folder:
//   runs/<run id>.json   one record per finished run (the source of truth)
//   results.jsonl        every record of the current config, in run order (derived, rebuilt)
//   .lock                held (flock) while a sweep writes here
// A record file appears complete or not at all: it is written to a temporary name, fsynced and
// renamed over its final name, and the folder is fsynced. Its name is the run id, so a run can
// never be recorded twice. A sweep killed at any point leaves at most a temporary file behind,
// which the next load removes; the interrupted run simply runs again.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sweep/grid.h"

namespace shoal::sweep {

class ResultStore {
 public:
  // Creates dir and dir/runs when missing and takes the folder's lock; FileError when the
  // folder cannot be created or another sweep holds the lock.
  explicit ResultStore(std::string dir);
  ~ResultStore();
  ResultStore(const ResultStore&) = delete;
  ResultStore& operator=(const ResultStore&) = delete;

  const std::string& dir() const { return dir_; }

  // The stored records by run id. Removes leftovers of interrupted writes. FileError naming the
  // file for a record that is not valid JSON or whose id does not match its name.
  std::map<std::string, nlohmann::json> load() const;

  // Stores a record (an object with a string "id"), replacing any record of that id.
  void put(const nlohmann::json& record) const;

  // Rewrites results.jsonl (atomically): one line per run that has a record, in run order,
  // each record with the run's "index" added. Returns the file's path.
  std::string write_results(const std::vector<SweepRun>& runs,
                            const std::map<std::string, nlohmann::json>& records) const;

 private:
  std::string dir_;
  int lock_fd_ = -1;
};

}  // namespace shoal::sweep
