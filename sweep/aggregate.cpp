#include "sweep/aggregate.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <set>

#include "core/error.h"
#include "io/svg_plot.h"
#include "io/text_file.h"
#include "sweep/store.h"

namespace shoal::sweep {
namespace {

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s) q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string number(double v) {
  if (std::isnan(v)) return "";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

// A grid value as a cell or a label: strings without quotes, anything else as JSON.
std::string value_text(const nlohmann::json& v) {
  return v.is_string() ? v.get<std::string>() : v.dump();
}

std::string file_safe(const std::string& s) {
  std::string out;
  for (char c : s)
    out += std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' ? c : '_';
  return out;
}

}  // namespace

std::map<std::string, double> flatten_numbers(const nlohmann::json& j, const std::string& prefix) {
  std::map<std::string, double> out;
  if (j.is_object()) {
    for (const auto& [k, v] : j.items())
      out.merge(flatten_numbers(v, prefix.empty() ? k : prefix + "." + k));
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      out.merge(flatten_numbers(j[i], prefix + "[" + std::to_string(i) + "]"));
  } else if (j.is_number()) {
    out[prefix] = j.get<double>();
  } else if (j.is_boolean()) {
    out[prefix] = j.get<bool>() ? 1.0 : 0.0;
  }
  return out;
}

std::vector<ConfigAggregate> aggregate(const std::vector<SweepRun>& runs,
                                       const std::map<std::string, nlohmann::json>& records) {
  std::vector<ConfigAggregate> result;
  // Runs of a configuration are adjacent (seeds innermost), so one pass groups them.
  std::map<std::string, std::vector<double>> values;
  auto flush = [&] {
    if (result.empty()) return;
    for (const auto& [name, v] : values) result.back().metrics[name] = summarize(v);
    values.clear();
  };
  for (const auto& run : runs) {
    const auto it = records.find(run.id);
    if (it == records.end()) continue;
    if (result.empty() || result.back().config_id != run.config_id) {
      flush();
      result.push_back({run.config_id, run.params, 0, {}});
    }
    ++result.back().runs;
    for (const auto& [k, v] : flatten_numbers(it->second.value("metrics", nlohmann::json())))
      values[k].push_back(v);
    for (const auto& [k, v] : flatten_numbers(it->second.value("timing", nlohmann::json())))
      values["timing." + k].push_back(v);
  }
  flush();
  return result;
}

void write_aggregate_csv(const std::string& path, const SweepConfig& config,
                         const std::vector<ConfigAggregate>& aggregates) {
  std::set<std::string> names;
  for (const auto& a : aggregates)
    for (const auto& [k, s] : a.metrics) names.insert(k);
  std::string text = "config_id";
  for (const auto& [key, values] : config.grid) text += "," + csv_field(key);
  text += ",runs";
  for (const auto& n : names)
    text +=
        "," + csv_field(n + "_mean") + "," + csv_field(n + "_std") + "," + csv_field(n + "_ci95");
  text += "\n";
  for (const auto& a : aggregates) {
    text += a.config_id;
    for (const auto& [key, values] : config.grid)
      text += "," + csv_field(value_text(a.params[key]));
    text += "," + std::to_string(a.runs);
    for (const auto& n : names) {
      const auto it = a.metrics.find(n);
      if (it == a.metrics.end()) {
        text += ",,,";
        continue;
      }
      text += "," + number(it->second.mean) + "," + number(it->second.std) + "," +
              number(it->second.ci95);
    }
    text += "\n";
  }
  write_file_atomically(path, text);
}

namespace {

// Without "plots" in the config: every non-array metric against the first numeric grid key
// with 2+ values (none when there is no such key).
std::vector<PlotSpec> default_plots(const SweepConfig& config,
                                    const std::vector<ConfigAggregate>& aggregates) {
  std::string x;
  for (const auto& [key, values] : config.grid) {
    bool numeric = values.size() > 1;
    for (const auto& v : values) numeric = numeric && v.is_number();
    if (numeric && x.empty()) x = key;
  }
  if (x.empty()) return {};
  std::set<std::string> names;
  for (const auto& a : aggregates)
    for (const auto& [k, s] : a.metrics)
      if (k.find('[') == std::string::npos) names.insert(k);
  std::vector<PlotSpec> plots;
  for (const auto& n : names) plots.push_back({x, n});
  return plots;
}

// One plot: a series per combination of the other grid values, mean with its 95% CI, points in
// increasing x. ConfigError when spec.y is no metric of the records.
LinePlot build_plot(const SweepConfig& config, const PlotSpec& spec,
                    const std::vector<ConfigAggregate>& aggregates) {
  static const char* kColors[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                  "#ff7f0e", "#8c564b", "#e377c2", "#17becf"};
  LinePlot plot;
  plot.title = config.name + ": " + spec.y + " (mean, 95% CI)";
  plot.x_label = spec.x;
  plot.y_label = spec.y;
  plot.log_x = spec.log_x;
  plot.log_y = spec.log_y;
  std::map<std::string, std::size_t> series_of;  // other grid values -> series
  bool found = false;
  for (const auto& a : aggregates) {
    const auto it = a.metrics.find(spec.y);
    if (it == a.metrics.end()) continue;
    found = true;
    std::string label;
    for (const auto& [key, values] : config.grid)
      if (key != spec.x && values.size() > 1)
        label += (label.empty() ? "" : ", ") + key + "=" + value_text(a.params[key]);
    if (label.empty()) label = spec.y;
    auto [pos, fresh] = series_of.emplace(label, plot.series.size());
    if (fresh) {
      PlotSeries s;
      s.name = label;
      s.color = kColors[plot.series.size() % std::size(kColors)];
      plot.series.push_back(s);
    }
    auto& s = plot.series[pos->second];
    s.x.push_back(a.params[spec.x].get<double>());
    s.y.push_back(it->second.mean);
    s.error.push_back(std::isnan(it->second.ci95) ? 0.0 : it->second.ci95);
  }
  if (!found) {
    std::string valid;
    for (const auto& [k, s] : aggregates.front().metrics) valid += (valid.empty() ? "" : ", ") + k;
    throw ConfigError("sweep config: plot y = \"" + spec.y +
                      "\" is not a metric of the records; metrics: " + valid);
  }
  for (auto& s : plot.series) {
    std::vector<std::size_t> order(s.x.size());
    for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return s.x[a] < s.x[b]; });
    PlotSeries sorted = s;
    for (std::size_t i = 0; i < order.size(); ++i) {
      sorted.x[i] = s.x[order[i]];
      sorted.y[i] = s.y[order[i]];
      sorted.error[i] = s.error[order[i]];
    }
    s = sorted;
  }
  return plot;
}

}  // namespace

std::vector<std::string> write_plots(const std::string& dir, const SweepConfig& config,
                                     const std::vector<ConfigAggregate>& aggregates) {
  const std::vector<PlotSpec> plots =
      config.plots_given ? config.plots : default_plots(config, aggregates);
  if (plots.empty() || aggregates.empty()) return {};
  std::filesystem::create_directories(dir);
  std::vector<std::string> files;
  for (const auto& spec : plots) {
    const LinePlot plot = build_plot(config, spec, aggregates);
    const std::string path =
        (std::filesystem::path(dir) / (file_safe(spec.y) + "_vs_" + file_safe(spec.x) + ".svg"))
            .string();
    write_file_atomically(path, render_svg(plot));
    files.push_back(path);
  }
  return files;
}

}  // namespace shoal::sweep
