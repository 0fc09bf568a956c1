#pragma once
// The fish maze experiment's report (docs/nexting.md): the per-trial summary as CSV and the
// errors-per-trial plot beside the guppies' learning curve.

#include <string>

#include "io/svg_plot.h"
#include "learners/nexting/fish_experiment.h"

namespace shoal {

// One row per method and trial; FileError naming the path when it cannot be written.
void write_fish_csv(const std::string& path, const FishExperimentResult& result);

// Errors per trial per method (mean +- standard error over fish) beside the guppies of
// Lucon-Xiccato & Bisazza 2017 ("Complex maze learning by fish"). `setup` goes into the title
// (e.g. "combine mean, lookahead step").
LinePlot fish_errors_plot(const FishExperimentResult& result, const std::string& setup);

}  // namespace shoal
