#include "learners/nexting/fish_report.h"

#include <cmath>
#include <fstream>
#include <map>

#include "core/error.h"

namespace shoal {

void write_fish_csv(const std::string& path, const FishExperimentResult& r) {
  std::ofstream out(path);
  out << "method,trial,num_fish,mean_errors,std_errors,mean_length,reached_goal\n";
  for (const auto& s : r.summary)
    out << '"' << s.method << "\"," << s.trial << ',' << s.num_fish << ',' << s.mean_errors << ','
        << s.std_errors << ',' << s.mean_length << ',' << s.reached_goal << '\n';
  if (!out) throw FileError(path + ": cannot write the CSV");
}

LinePlot fish_errors_plot(const FishExperimentResult& r, const std::string& setup) {
  static const char* colors[] = {"#d62728", "#1f77b4", "#2ca02c", "#9467bd", "#ff7f0e"};
  LinePlot plot;
  plot.title = "Fish maze: errors per trial (" + setup + ")";
  plot.x_label = "trial (day)";
  plot.y_label = "errors per trial (mean +- s.e.)";
  std::map<std::string, std::size_t> index;
  for (const auto& s : r.summary) {
    if (!index.count(s.method)) {
      index[s.method] = plot.series.size();
      PlotSeries p;
      p.name = s.method + " (n=" + std::to_string(s.num_fish) + ")";
      p.color = colors[plot.series.size() % 5];
      plot.series.push_back(p);
    }
    auto& p = plot.series[index[s.method]];
    p.x.push_back(s.trial);
    p.y.push_back(s.mean_errors);
    p.error.push_back(s.std_errors / std::sqrt(static_cast<double>(s.num_fish)));
  }
  // The guppies: 68% correct choices on day 1, over 80% by day 5, over six junctions, i.e. about
  // 1.9 -> 1.2 errors per trial; the paper gives only the end points.
  PlotSeries guppy;
  guppy.name = "guppies, 6 junctions";
  guppy.x = {1, 5};
  guppy.y = {6 * (1 - 0.68), 6 * (1 - 0.80)};
  guppy.color = "#000000";
  guppy.dashed = true;
  plot.series.push_back(guppy);
  return plot;
}

}  // namespace shoal
