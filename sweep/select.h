#pragma once
// `shoal sweep --only KEY=VALUE`: run part of a sweep (one arm, a few seeds) into the same store,
// with the same run ids, so the rest of the sweep resumes from what the part stored.

#include <string>
#include <vector>

#include "sweep/grid.h"

namespace shoal::sweep {

// The runs matching every filter. A filter is KEY=VALUE: KEY is a run parameter, or a dotted path
// into an object-valued one ("expert.arm"), and VALUE is JSON ({} , 0.5, "x") or else a plain
// string ("symbolic,sync"); KEY "seed" takes a seed or a range "A-B". Filters on the same key are
// alternatives, filters on different keys must all hold. ConfigError naming the filter when it
// is not KEY=VALUE, has a bad seed range, or matches no run of the sweep.
std::vector<SweepRun> select_runs(const std::vector<SweepRun>& runs,
                                  const std::vector<std::string>& only);

}  // namespace shoal::sweep
