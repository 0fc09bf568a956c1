#pragma once
// The curriculum experiment's tables and figures (docs/a3c.md) from the records of its runs, in
// run order: table1.json / .csv (pre-training), table2.json / .csv (fine-tuning against the
// baseline, with the rank tests and censoring), learning curves (SVG) and the
// action-probability heat maps of the baseline and each expert on the target map; and the
// curriculum on generated levels. Fed by the `a3c_pretrain`, `a3c_finetune` and
// `a3c_generalize` sweep kinds (sweep/a3c_runner.h, sweep/a3c_generalize_runner.h), which
// `shoal a3c curriculum` runs as well.

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace shoal::a3c {

// table1.json/.csv and the pre-training curves into out_dir; returns the files written.
std::vector<std::string> write_pretrain_report(const std::string& out_dir,
                                               const std::vector<nlohmann::json>& records);
// table2.json/.csv, the fine-tuning curves and the heat maps into out_dir (checkpoints named by
// the records are read relative to it); returns the files written.
std::vector<std::string> write_finetune_report(const std::string& out_dir,
                                               const std::vector<nlohmann::json>& records);
// The curriculum at scale (docs/generalization.md), from `a3c_generalize` records with a test
// threshold: steps_to_test_threshold.json/.csv with Table 2's columns and tests, each arm
// against the arm "scratch" of its setup. Writes nothing (and returns {}) when no record has a
// threshold.
std::vector<std::string> write_generalize_report(const std::string& out_dir,
                                                 const std::vector<nlohmann::json>& records);

}  // namespace shoal::a3c
