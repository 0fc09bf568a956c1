#pragma once
// Which build wrote a record, and whether another machine can rebuild it. A record is marked
// deterministic only if its run can be redone bit for bit from the source: the same commit built
// again with the same compiler, flags and CPU kind (docs/sweeps.md, "Records of a dirty build";
// what else the guarantee needs is in docs/a3c.md and docs/world_model.md, "What determinism
// covers"). A build from a working tree with uncommitted changes (`git describe --dirty` gives
// "<commit>-dirty") or from a tree without git ("unknown") names no source that can be checked
// out again, so its records are refused the mark: they say why, and whether the run would give
// the same bits again on this very binary.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace shoal::sweep {

// `git describe --always --dirty` of the source tree when this binary was built (computed at
// every build by cmake/build_commit.cmake), or "unknown".
const std::string& build_commit();

// Why the records of a build at `commit` cannot be redone from its source elsewhere; "" when
// they can (`commit` names a clean commit).
std::string unrebuildable_reason(const std::string& commit);

// The determinism fields of a record written by a build at `commit`, for a run that is
// (`run_deterministic`) or is not a function of its parameters and seed, of a kind that is
// deterministic for every run (`kind_deterministic`, RunnerKind::deterministic) or not:
// - a clean commit: "deterministic": run_deterministic for a kind that is not deterministic,
//   nothing for one that is (its records are deterministic by the kind's contract);
// - otherwise: "deterministic": false, "run_deterministic": run_deterministic (redoing the run
//   on this binary gives the same bits) and "unrebuildable": the reason.
// `builds` are the builds that trained the run (sweep/build_ledger.h), the last being `commit`;
// empty or just `commit` for a run that one build trained. A run resumed by another build is
// treated as unrebuildable: no single commit is known to give its bits, unless the learner's
// arithmetic was the same in every build, which the record cannot show.
void mark_determinism(nlohmann::json& record, bool kind_deterministic, bool run_deterministic,
                      const std::string& commit, const std::vector<std::string>& builds = {});

// Why a run that `builds` trained in turn cannot be redone by one commit; "" when one build did.
std::string several_builds_reason(const std::vector<std::string>& builds);

// Whether a build at `commit` may redo the run of `record` (an expert whose checkpoint is absent,
// sweep/a3c_runner.cpp) expecting the recorded bits. Yes for "deterministic": true from a clean
// commit; for a record of an unrebuildable build (a dirty tree, even one written before this
// rule, which said "deterministic": true) only on a build that says the same commit, since only
// that binary may hold the same source. The caller still compares the parameters' hash.
bool redoable_by(const nlohmann::json& record, const std::string& commit);

// Why redoable_by(record, commit) is false, for an error message.
std::string not_redoable_reason(const nlohmann::json& record, const std::string& commit);

// Defined in the file that cmake/build_commit.cmake generates.
const char* build_commit_text();

}  // namespace shoal::sweep
