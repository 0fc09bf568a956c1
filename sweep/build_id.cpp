#include "sweep/build_id.h"

namespace shoal::sweep {
namespace {

const char* const kDirtySuffix = "-dirty";

// The commit a record's timing names; records written before timing.commit existed name none.
std::string record_commit(const nlohmann::json& record) {
  const auto t = record.find("timing");
  if (t == record.end() || !t->is_object()) return "unknown";
  const auto c = t->find("commit");
  return c != t->end() && c->is_string() ? c->get<std::string>() : "unknown";
}

// A record's own claim: its run gave bits that depend on its parameters and seed only. A record
// of a clean build carries it as "deterministic", one of an unrebuildable build as
// "run_deterministic" (mark_determinism); older records of dirty builds as "deterministic".
bool run_was_deterministic(const nlohmann::json& record) {
  return record.value("run_deterministic", record.value("deterministic", false));
}

}  // namespace

const std::string& build_commit() {
  static const std::string commit = build_commit_text();
  return commit;
}

std::string unrebuildable_reason(const std::string& commit) {
  if (commit.empty() || commit == "unknown")
    return "the build's commit is unknown (built without git or outside a checkout), so no "
           "source can be checked out to rebuild it";
  const std::string suffix = kDirtySuffix;
  if (commit.size() > suffix.size() &&
      commit.compare(commit.size() - suffix.size(), suffix.size(), suffix) == 0)
    return "built from a working tree with uncommitted changes (" + commit +
           "), so no commit holds its source";
  return "";
}

std::string several_builds_reason(const std::vector<std::string>& builds) {
  if (builds.size() < 2) return "";
  std::string list;
  for (std::size_t i = 0; i < builds.size(); ++i)
    list += (i == 0 ? "" : i + 1 == builds.size() ? " and then " : ", then ") + builds[i];
  return "resumed by another build: trained by " + list +
         ", so no single commit is known to give its bits (only if the learners' arithmetic is "
         "the same in all of them: the golden hashes in tests/learners/golden_hashes_test.cpp)";
}

void mark_determinism(nlohmann::json& record, bool kind_deterministic, bool run_deterministic,
                      const std::string& commit, const std::vector<std::string>& builds) {
  std::string why = unrebuildable_reason(commit);
  if (why.empty()) why = several_builds_reason(builds);
  if (why.empty()) {
    if (!kind_deterministic) record["deterministic"] = run_deterministic;
    return;
  }
  record["deterministic"] = false;
  record["run_deterministic"] = run_deterministic;
  record["unrebuildable"] = why;
}

bool redoable_by(const nlohmann::json& record, const std::string& commit) {
  if (!run_was_deterministic(record)) return false;
  const std::string written_by = record_commit(record);
  return unrebuildable_reason(written_by).empty() || written_by == commit;
}

std::string not_redoable_reason(const nlohmann::json& record, const std::string& commit) {
  if (!run_was_deterministic(record)) return "its run was not deterministic";
  const std::string written_by = record_commit(record);
  if (redoable_by(record, commit)) return "";
  return "its build cannot be rebuilt (" + unrebuildable_reason(written_by) +
         ") and this build is another (" + commit + ")";
}

}  // namespace shoal::sweep
