#include "io/svg_plot.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace shoal {
namespace {

// Escapes the characters XML gives a meaning to.
std::string xml(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A "nice" tick step (1, 2 or 5 times a power of ten) giving about `count` ticks over span.
double tick_step(double span, int count) {
  const double raw = span / count;
  const double p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * p) return m * p;
  return 10.0 * p;
}

std::string num(double x) {
  std::ostringstream s;
  s << std::round(x * 1e6) / 1e6;
  return s.str();
}

// A tick label in one form for every size: thousands, millions and billions with k, M and G
// (0, 500k, 1M, 1.5M), where the stream's default would print 500000 beside 1e+06.
std::string tick_text(double x) {
  const double a = std::abs(x);
  if (a >= 1e9) return num(x / 1e9) + "G";
  if (a >= 1e6) return num(x / 1e6) + "M";
  if (a >= 1e3) return num(x / 1e3) + "k";
  return num(x);
}

// 10^e as a short label: 1, 10, 100, 1k, 10k, 100k, 1M, ..., 1G, then 1e12 and on.
std::string power_of_ten_text(double e) {
  const int k = static_cast<int>(std::lround(e));
  if (k < 0 || k >= 12) return "1e" + std::to_string(k);
  static const char* kSuffix[] = {"", "k", "M", "G"};
  std::string digits = "1";
  for (int i = 0; i < k % 3; ++i) digits += "0";
  return digits + kSuffix[k / 3];
}

// The data ranges and the plot area inside the margins, with the data -> pixel maps.
// On a log axis its range and map work in log10 of the value.
struct Frame {
  double x0 = INFINITY, x1 = -INFINITY, y0 = 0.0, y1 = -INFINITY, ystep = 1;
  double left = 70, right = 220, top = 40, bottom = 60, w = 0, h = 0;
  bool log_x = false, log_y = false;
  double total_width = 0;  // the picture: plot area, margins and legend
  double axis_x(double x) const { return log_x ? std::log10(x) : x; }
  double axis_y(double y) const { return log_y ? std::log10(y) : y; }
  double px(double x) const { return left + (axis_x(x) - x0) / (x1 - x0) * w; }
  double py(double y) const { return top + (1.0 - (axis_y(y) - y0) / (y1 - y0)) * h; }
  // Where a y tick at axis value v (log10 of the value on a log axis) is drawn.
  double py_axis(double v) const { return top + (1.0 - (v - y0) / (y1 - y0)) * h; }
};

// Data ranges over every point and error bar; y always includes 0 and is rounded out to ticks.
Frame plot_frame(const LinePlot& plot) {
  Frame f;
  f.log_x = plot.log_x;
  f.log_y = plot.log_y;
  if (f.log_y) f.y0 = INFINITY;  // a log axis need not include 0 (it cannot)
  for (const auto& s : plot.series) {
    if (s.x.size() != s.y.size() || (!s.error.empty() && s.error.size() != s.y.size()))
      throw InvalidArgument("render_svg: series \"" + s.name + "\" has " +
                            std::to_string(s.x.size()) + " x, " + std::to_string(s.y.size()) +
                            " y and " + std::to_string(s.error.size()) + " error values");
    for (std::size_t i = 0; i < s.x.size(); ++i) {
      const double e = s.error.empty() ? 0.0 : s.error[i];
      if (plot.log_x && !(s.x[i] > 0))
        throw InvalidArgument("render_svg: series \"" + s.name + "\" has x = " + num(s.x[i]) +
                              " on a log x axis of \"" + plot.title + "\" (x must be > 0)");
      if (plot.log_y && !(s.y[i] > 0))
        throw InvalidArgument("render_svg: series \"" + s.name + "\" has y = " + num(s.y[i]) +
                              " on a log y axis of \"" + plot.title + "\" (y must be > 0)");
      f.x0 = std::min(f.x0, f.axis_x(s.x[i]));
      f.x1 = std::max(f.x1, f.axis_x(s.x[i]));
      // On a log axis an error bar reaching 0 or below is cut at the axis (below).
      f.y0 = std::min(f.y0, f.axis_y(plot.log_y && s.y[i] - e <= 0 ? s.y[i] : s.y[i] - e));
      f.y1 = std::max(f.y1, f.axis_y(s.y[i] + e));
    }
  }
  if (!(f.x1 >= f.x0))
    throw InvalidArgument("render_svg: no points to draw in \"" + plot.title + "\"");
  if (f.x1 == f.x0) f.x1 = f.x0 + 1;
  // A log axis spans whole decades, so that both ends carry a tick.
  if (f.log_x) {
    f.x0 = std::floor(f.x0 + 1e-9);
    f.x1 = std::max(std::ceil(f.x1 - 1e-9), f.x0 + 1);
  }
  if (f.log_y) {
    f.y0 = std::floor(f.y0 + 1e-9);
    f.y1 = std::max(std::ceil(f.y1 - 1e-9), f.y0 + 1);
    f.ystep = 1;  // a decade
  } else {
    if (f.y1 <= f.y0) f.y1 = f.y0 + 1;
    f.ystep = tick_step(f.y1 - f.y0, 6);
    f.y1 = std::ceil(f.y1 / f.ystep) * f.ystep;
    f.y0 = std::floor(f.y0 / f.ystep) * f.ystep;
  }
  f.w = plot.width - f.left - f.right;
  f.h = plot.height - f.top - f.bottom;
  // The legend sits right of the plot: widen the picture (not the plot) for long series names,
  // at about 7 pixels per character of the 12-pixel font.
  std::size_t longest = 0;
  for (const auto& s : plot.series) longest = std::max(longest, s.name.size());
  f.right = std::max(f.right, 60.0 + 7.0 * static_cast<double>(longest));
  f.total_width = f.left + f.w + f.right;
  return f;
}

// The title, axes, ticks, grid and axis labels.
void draw_axes(std::ostringstream& o, const LinePlot& plot, const Frame& f) {
  const double left = f.left, top = f.top, w = f.w, h = f.h;
  o << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << f.total_width << "\" height=\""
    << plot.height << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
    << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
    << "<text x=\"" << f.total_width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"15\">"
    << xml(plot.title) << "</text>\n";
  o << "<g stroke=\"#444\">\n<line x1=\"" << left << "\" y1=\"" << top + h << "\" x2=\"" << left + w
    << "\" y2=\"" << top + h << "\"/>\n<line x1=\"" << left << "\" y1=\"" << top << "\" x2=\""
    << left << "\" y2=\"" << top + h << "\"/>\n</g>\n";
  for (double y = f.y0; y <= f.y1 + f.ystep * 1e-9; y += f.ystep) {
    const double at = f.py_axis(y);
    o << "<line x1=\"" << left << "\" y1=\"" << num(at) << "\" x2=\"" << left + w << "\" y2=\""
      << num(at) << "\" stroke=\"#ddd\"/>\n<text x=\"" << left - 6 << "\" y=\"" << num(at + 4)
      << "\" text-anchor=\"end\">" << (f.log_y ? power_of_ten_text(y) : tick_text(y))
      << "</text>\n";
  }
  const auto x_tick = [&](double at, const std::string& label) {
    o << "<text x=\"" << num(at) << "\" y=\"" << top + h + 18 << "\" text-anchor=\"middle\">"
      << label << "</text>\n";
  };
  if (f.log_x) {
    // A tick at every power of ten in range (x0, x1 are log10 here).
    for (double e = std::ceil(f.x0 - 1e-9); e <= f.x1 + 1e-9; e += 1)
      x_tick(f.left + (e - f.x0) / (f.x1 - f.x0) * w, power_of_ten_text(e));
  } else {
    const double span = f.x1 - f.x0;
    const double xstep = tick_step(span, 6) < 1 && span <= 10 ? 1.0 : tick_step(span, 6);
    for (double x = std::ceil(f.x0 / xstep) * xstep; x <= f.x1 + xstep * 1e-9; x += xstep)
      x_tick(f.px(x), tick_text(x));
  }
  o << "<text x=\"" << left + w / 2 << "\" y=\"" << plot.height - 18 << "\" text-anchor=\"middle\">"
    << xml(plot.x_label) << "</text>\n"
    << "<text transform=\"translate(18," << top + h / 2 << ") rotate(-90)\" text-anchor=\"middle\">"
    << xml(plot.y_label) << "</text>\n";
}

// Each series: error bars, the line, the points; then its legend entry.
void draw_series(std::ostringstream& o, const LinePlot& plot, const Frame& f) {
  for (std::size_t k = 0; k < plot.series.size(); ++k) {
    const auto& s = plot.series[k];
    const std::string dash = s.dashed ? " stroke-dasharray=\"6,4\"" : "";
    for (std::size_t i = 0; i < s.error.size(); ++i)
      o << "<line x1=\"" << num(f.px(s.x[i])) << "\" y1=\""
        << num(f.log_y && s.y[i] - s.error[i] <= 0 ? f.py_axis(f.y0) : f.py(s.y[i] - s.error[i]))
        << "\" x2=\"" << num(f.px(s.x[i])) << "\" y2=\"" << num(f.py(s.y[i] + s.error[i]))
        << "\" stroke=\"" << s.color << "\"/>\n";
    o << "<polyline fill=\"none\" stroke=\"" << s.color << "\" stroke-width=\"2\"" << dash
      << " points=\"";
    for (std::size_t i = 0; i < s.x.size(); ++i)
      o << num(f.px(s.x[i])) << "," << num(f.py(s.y[i])) << " ";
    o << "\"/>\n";
    for (std::size_t i = 0; i < s.x.size(); ++i)
      o << "<circle cx=\"" << num(f.px(s.x[i])) << "\" cy=\"" << num(f.py(s.y[i]))
        << "\" r=\"3\" fill=\"" << s.color << "\"/>\n";
    const double ly = f.top + 10 + 20.0 * static_cast<double>(k);
    o << "<line x1=\"" << f.left + f.w + 15 << "\" y1=\"" << ly << "\" x2=\"" << f.left + f.w + 45
      << "\" y2=\"" << ly << "\" stroke=\"" << s.color << "\" stroke-width=\"2\"" << dash
      << "/>\n<text x=\"" << f.left + f.w + 50 << "\" y=\"" << ly + 4 << "\">" << xml(s.name)
      << "</text>\n";
  }
}

}  // namespace

std::string render_svg(const LinePlot& plot) {
  const Frame f = plot_frame(plot);
  std::ostringstream o;
  draw_axes(o, plot, f);
  draw_series(o, plot, f);
  o << "</svg>\n";
  return o.str();
}

void write_svg(const std::string& path, const LinePlot& plot) {
  const std::string text = render_svg(plot);
  std::ofstream out(path, std::ios::binary);
  out << text;
  if (!out) throw FileError(path + ": cannot write the SVG plot");
}

}  // namespace shoal
