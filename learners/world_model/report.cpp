#include "learners/world_model/report.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>

#include "core/error.h"
#include "io/svg_plot.h"

namespace shoal::wm {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The thesis' results table: planner success by training h_max.
const std::map<std::string, std::vector<double>>& success_table() {
  static const std::map<std::string, std::vector<double>> t = {
      {"linear", {.534, .508, .794, .866, .974, .946}},
      {"complex", {.432, .688, .912, .978, .984, .986, .986, .982}}};
  return t;
}

// The thesis' NMI of the complex game at steps 0-3, for h_max 3 and 8.
const std::map<std::int64_t, std::vector<double>>& nmi_table() {
  static const std::map<std::int64_t, std::vector<double>> t = {{3, {.826, .306, .120, .076}},
                                                                {8, {.804, .363, .212, .369}}};
  return t;
}

std::string optional_text(std::optional<double> v) {
  if (!v) return "";
  std::ostringstream s;
  s << *v;
  return s.str();
}

// The results of one (game, h_max, split), pooled.
struct Cell {
  std::int64_t games = 0, seeds = 0;
  double successes = 0, samples = 0, train_seconds = 0;
  std::vector<double> nmi;
  std::int64_t nmi_runs = 0;
};

const json& need(const json& r, const char* key) {
  if (!r.is_object() || !r.contains(key))
    throw InvalidArgument("write_report: result " + r.dump() + " has no \"" + key + "\"");
  return r.at(key);
}

using CellKey = std::tuple<std::string, std::int64_t, std::string>;  // game, h_max, split
using Cells = std::map<CellKey, Cell>;

// Pools the results by (game, h_max, split): games and successes add up, samples and seconds
// are averaged over the seeds later, NMI per step summed over the runs that have it.
Cells pool_results(const std::vector<json>& results) {
  Cells cells;
  for (const auto& r : results) {
    const CellKey key{need(r, "game").get<std::string>(), need(r, "h_max").get<std::int64_t>(),
                      need(r, "split").get<std::string>()};
    Cell& c = cells[key];
    const auto games = need(r, "games").get<std::int64_t>();
    c.games += games;
    c.successes += need(r, "success").get<double>() * static_cast<double>(games);
    c.samples += need(r, "samples").get<double>();
    c.train_seconds += need(r, "train_seconds").get<double>();
    ++c.seeds;
    if (r.contains("nmi")) {
      const auto nmi = r.at("nmi").get<std::vector<double>>();
      if (c.nmi.size() < nmi.size()) c.nmi.resize(nmi.size(), 0.0);
      for (std::size_t j = 0; j < nmi.size(); ++j) c.nmi[j] += nmi[j];
      ++c.nmi_runs;
    }
  }
  return cells;
}

// success.csv and its plot: one row per cell, sorted by game then h_max.
void write_success(const Cells& cells, const fs::path& out, std::vector<std::string>& files) {
  const fs::path success_csv = out / "success.csv";
  std::ofstream csv(success_csv);
  csv << "game,h_max,success,games,samples,train_seconds,author,split,seeds\n";
  LinePlot sp;
  sp.title = "BFS planner success (depth 5) by training h_max";
  sp.x_label = "h_max";
  sp.y_label = "success over games";
  std::map<std::string, PlotSeries> ours;
  for (const auto& [key, c] : cells) {
    const auto& [game, h, split] = key;
    const double success = c.games ? c.successes / static_cast<double>(c.games) : 0.0;
    csv << game << ',' << h << ',' << success << ',' << c.games << ','
        << c.samples / static_cast<double>(c.seeds) << ','
        << c.train_seconds / static_cast<double>(c.seeds) << ','
        << optional_text(author_success(game, h)) << ',' << split << ',' << c.seeds << '\n';
    PlotSeries& s = ours[game + " (shoal, " + split + ")"];
    s.x.push_back(static_cast<double>(h));
    s.y.push_back(success);
  }
  csv.close();
  if (!csv) throw FileError(success_csv.string() + ": cannot write");
  files.push_back(success_csv.string());
  const char* colors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd"};
  int ci = 0;
  for (auto& [name, s] : ours) {
    s.name = name;
    s.color = colors[ci++ % 4];
    sp.series.push_back(s);
  }
  ci = 0;
  for (const auto& [game, v] : success_table()) {
    PlotSeries s;
    s.name = game + " (author)";
    for (std::size_t i = 0; i < v.size(); ++i) s.x.push_back(i + 1.0), s.y.push_back(v[i]);
    s.dashed = true;
    s.color = colors[ci++ % 4];
    sp.series.push_back(s);
  }
  write_svg((out / "success.svg").string(), sp);
  files.push_back((out / "success.svg").string());
}

// nmi.csv and one plot per game (nmi_<game>.svg): every cell with NMI, by step, coloured by
// h_max, and on the complex game's plot the author's curves dashed. (One plot for both games
// gave two series of each colour.)
void write_nmi(const Cells& cells, const fs::path& out, std::vector<std::string>& files) {
  const fs::path nmi_csv = out / "nmi.csv";
  std::ofstream ncsv(nmi_csv);
  ncsv << "game,h_max,step,nmi,author,split\n";
  const char* pal[] = {"#1f77b4", "#ff7f0e", "#2ca02c", "#d62728",
                       "#9467bd", "#8c564b", "#e377c2", "#7f7f7f"};
  std::map<std::string, LinePlot> plots;
  for (const auto& [key, c] : cells) {
    if (c.nmi_runs == 0) continue;
    const auto& [game, h, split] = key;
    LinePlot& np = plots[game];
    if (np.title.empty()) {
      np.title = "NMI of k-means clusters vs true digit by simulated step, " + game + " game";
      np.x_label = "simulated step";
      np.y_label = "NMI (geometric)";
    }
    PlotSeries s;
    s.name = "h_max=" + std::to_string(h) + " (" + split + ")";
    for (std::size_t j = 0; j < c.nmi.size(); ++j) {
      const double v = c.nmi[j] / static_cast<double>(c.nmi_runs);
      ncsv << game << ',' << h << ',' << j << ',' << v << ','
           << optional_text(author_nmi(game, h, static_cast<std::int64_t>(j))) << ',' << split
           << '\n';
      s.x.push_back(static_cast<double>(j));
      s.y.push_back(v);
    }
    s.color = pal[(h - 1) % 8];
    np.series.push_back(s);
  }
  ncsv.close();
  if (!ncsv) throw FileError(nmi_csv.string() + ": cannot write");
  files.push_back(nmi_csv.string());
  for (auto& [game, np] : plots) {
    if (game == "complex")
      for (const auto& [h, v] : nmi_table()) {
        PlotSeries s;
        s.name = "h=" + std::to_string(h) + " (author)";
        for (std::size_t j = 0; j < v.size(); ++j)
          s.x.push_back(static_cast<double>(j)), s.y.push_back(v[j]);
        s.dashed = true;
        s.color = pal[(h - 1) % 8];
        np.series.push_back(s);
      }
    const std::string path = (out / ("nmi_" + game + ".svg")).string();
    write_svg(path, np);
    files.push_back(path);
  }
}

}  // namespace

std::optional<double> author_success(const std::string& game, std::int64_t h_max) {
  const auto it = success_table().find(game);
  if (it == success_table().end() || h_max < 1 ||
      h_max > static_cast<std::int64_t>(it->second.size()))
    return std::nullopt;
  return it->second[h_max - 1];
}

std::optional<double> author_nmi(const std::string& game, std::int64_t h_max, std::int64_t step) {
  const auto it = nmi_table().find(h_max);
  if (game != "complex" || it == nmi_table().end() || step < 0 ||
      step >= static_cast<std::int64_t>(it->second.size()))
    return std::nullopt;
  return it->second[step];
}

std::string game_name(const std::string& ops) {
  if (ops == "linear4" || ops == "linear") return "linear";
  return ops;
}

std::vector<std::string> write_report(const std::vector<json>& results,
                                      const std::string& out_dir) {
  if (results.empty()) throw InvalidArgument("write_report: no results");
  const Cells cells = pool_results(results);
  const fs::path out(out_dir.empty() ? "." : out_dir);
  fs::create_directories(out);
  std::vector<std::string> files;
  write_success(cells, out, files);
  write_nmi(cells, out, files);
  return files;
}

}  // namespace shoal::wm
