#pragma once
// A small SVG line-plot writer for experiment curves: series of (x, y) points with optional
// error bars, dashed reference lines, axes with ticks, a title and a legend. No dependencies.

#include <string>
#include <vector>

namespace shoal {

struct PlotSeries {
  std::string name;
  std::vector<double> x, y;
  std::vector<double> error;  // empty, or one half-height of an error bar per point
  std::string color = "#1f77b4";
  bool dashed = false;  // e.g. a reference drawn from published figures
};

struct LinePlot {
  std::string title, x_label, y_label;
  std::vector<PlotSeries> series;
  int width = 720, height = 480;
  // A logarithmic x axis (base 10, ticks at powers of ten), e.g. for batch sizes from 1k to 4M.
  // Every x must then be positive.
  bool log_x = false;
  // A logarithmic y axis the same way, for series that differ by orders of magnitude (fish-maze
  // and Monster Kong steps/s); every y (less its error bar) must then be positive.
  bool log_y = false;
};

// The plot as an SVG document. Throws InvalidArgument when a series' x, y (and error) lengths
// differ, nothing is to be drawn, or an x or y is not positive on a log axis.
std::string render_svg(const LinePlot& plot);

// Writes render_svg(plot) to path; FileError naming the path when it cannot be written.
void write_svg(const std::string& path, const LinePlot& plot);

}  // namespace shoal
