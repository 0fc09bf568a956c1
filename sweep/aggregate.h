#pragma once
// The aggregate of a sweep: per configuration (grid point), a summary of every numeric metric
// over its seeds, as a CSV table and as SVG plots.

#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/summary.h"
#include "sweep/grid.h"

namespace shoal::sweep {

// Numeric leaves of j by dotted path ("nexting.final_errors", "errors_per_trial[2]"); booleans
// count as 0/1, strings and nulls are skipped.
std::map<std::string, double> flatten_numbers(const nlohmann::json& j,
                                              const std::string& prefix = "");

struct ConfigAggregate {
  std::string config_id;
  nlohmann::json params;
  int64_t runs = 0;  // records found for this configuration
  // Flattened metrics, then "timing." + flattened timing fields.
  std::map<std::string, Summary> metrics;
};

// One entry per configuration that has at least one record, in run order.
std::vector<ConfigAggregate> aggregate(const std::vector<SweepRun>& runs,
                                       const std::map<std::string, nlohmann::json>& records);

// aggregate.csv: config_id, one column per grid key, runs, then <metric>_mean, <metric>_std,
// <metric>_ci95 (half-width) per metric. Empty cells where a value is undefined (n < 2).
void write_aggregate_csv(const std::string& path, const SweepConfig& config,
                         const std::vector<ConfigAggregate>& aggregates);

// The plots of config.plots, or by default every non-array metric against the first grid key
// whose values are numbers (none when there is no such key). One series per combination of the
// other grid keys; error bars are the 95% CI. Returns the files written under dir.
// ConfigError naming the metric when a plot's y is not a metric of the records.
std::vector<std::string> write_plots(const std::string& dir, const SweepConfig& config,
                                     const std::vector<ConfigAggregate>& aggregates);

}  // namespace shoal::sweep
