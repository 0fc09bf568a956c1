#pragma once
// The thesis table and curve from a set of evaluated models: success.csv and success.svg (planner
// success by game and training h_max, beside the author's), nmi.csv and nmi.svg (NMI by simulated
// step, beside the author's where the thesis gives it). Fed by `shoal worldmodel report` (the
// eval.json files of run folders) and by the `worldmodel` sweep kind (its records).

#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

namespace shoal::wm {

// The author's planner success (500 games, depth-5 BFS) for game "linear" (h_max 1-6) or
// "complex" (1-8); nullopt elsewhere.
std::optional<double> author_success(const std::string& game, std::int64_t h_max);
// The author's NMI at simulated step `step` for the complex game, given for h_max 3 and 8 at
// steps 0-3; nullopt elsewhere.
std::optional<double> author_nmi(const std::string& game, std::int64_t h_max, std::int64_t step);

// "linear4" (the author's 4-action linear game) and "linear" report as "linear"; "complex" as
// itself; an op list as itself.
std::string game_name(const std::string& ops);

// One evaluated model: {"game", "h_max", "split", "success", "games", "samples",
// "train_seconds", optional "nmi": [per step]}. Results of one (game, h_max, split) are pooled:
// success over all their games, samples and train_seconds averaged, NMI averaged per step,
// "seeds" = how many. Writes the four files into out_dir (created) and returns their paths.
// InvalidArgument when `results` is empty or a result lacks a key.
std::vector<std::string> write_report(const std::vector<nlohmann::json>& results,
                                      const std::string& out_dir);

}  // namespace shoal::wm
