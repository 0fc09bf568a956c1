#include "io/svg_plot.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/error.h"

namespace shoal {
namespace {

TEST(SvgPlot, DrawsEverySeriesAndLegend) {
  LinePlot p;
  p.title = "errors <per> trial";
  p.series.push_back({"a & b", {1, 2, 3}, {3, 2, 1}, {0.5, 0.5, 0.5}, "#ff0000", false});
  p.series.push_back({"ref", {1, 3}, {1.9, 1.2}, {}, "#000000", true});
  const std::string svg = render_svg(p);
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("</svg>"), std::string::npos);
  EXPECT_NE(svg.find("errors &lt;per&gt; trial"), std::string::npos);
  EXPECT_NE(svg.find("a &amp; b"), std::string::npos);
  EXPECT_NE(svg.find("stroke-dasharray"), std::string::npos);
  // One polyline per series, one circle per point.
  std::size_t lines = 0, circles = 0;
  for (std::size_t at = 0; (at = svg.find("<polyline", at)) != std::string::npos; ++at) ++lines;
  for (std::size_t at = 0; (at = svg.find("<circle", at)) != std::string::npos; ++at) ++circles;
  EXPECT_EQ(lines, 2u);
  EXPECT_EQ(circles, 5u);
}

TEST(SvgPlot, MismatchedSeriesIsAnError) {
  LinePlot p;
  p.series.push_back({"bad", {1, 2}, {1}, {}, "#000", false});
  EXPECT_THROW(render_svg(p), InvalidArgument);
  EXPECT_THROW(render_svg(LinePlot{}), InvalidArgument);
}

// The cx of every point, in order.
std::vector<double> circle_xs(const std::string& svg) {
  std::vector<double> xs;
  for (std::size_t at = 0; (at = svg.find("<circle cx=\"", at)) != std::string::npos; ++at)
    xs.push_back(std::stod(svg.substr(at + 12)));
  return xs;
}

TEST(SvgPlot, LogXPlacesPowersOfTenEvenlyAndLabelsThem) {
  LinePlot p;
  p.log_x = true;
  p.series.push_back({"s", {1e3, 1e4, 1e6}, {1, 2, 3}, {}, "#000", false});
  const std::string svg = render_svg(p);
  const auto xs = circle_xs(svg);
  ASSERT_EQ(xs.size(), 3u);
  // 1e4 is a third of the way from 1e3 to 1e6 on a log axis (on a linear one, 0.9 %).
  EXPECT_NEAR((xs[1] - xs[0]) / (xs[2] - xs[0]), 1.0 / 3.0, 1e-3);
  for (const char* label : {">1k<", ">10k<", ">100k<", ">1M<"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  p.series[0].x[1] = 0;
  EXPECT_THROW(render_svg(p), InvalidArgument);
}

std::vector<double> circle_ys(const std::string& svg) {
  std::vector<double> ys;
  for (std::size_t at = 0; (at = svg.find("\" cy=\"", at)) != std::string::npos; ++at)
    ys.push_back(std::stod(svg.substr(at + 6)));
  return ys;
}

// Series orders of magnitude apart (Monster Kong's ~8 M steps/s beside the fish maze's ~1.4 G)
// both stay readable: decades evenly spaced and labelled, 0 not forced into the range.
TEST(SvgPlot, LogYPlacesPowersOfTenEvenlyAndLabelsThem) {
  LinePlot p;
  p.log_y = true;
  p.series.push_back({"kong", {1, 2}, {8e6, 1e7}, {}, "#000", false});
  p.series.push_back({"fish", {1, 2}, {1e9, 1.4e9}, {1e10, 0}, "#111", false});
  const std::string svg = render_svg(p);
  const auto ys = circle_ys(svg);
  ASSERT_EQ(ys.size(), 4u);
  // 1e7 and 1e9 lie two decades apart, 8e6 just below 1e7.
  EXPECT_GT(ys[0], ys[1]);
  EXPECT_GT(ys[1] - ys[2], 0.3 * (ys[0] - ys[3]));
  for (const char* label : {">1M<", ">10M<", ">100M<", ">1G<", ">10G<"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  EXPECT_EQ(svg.find(">0<"), std::string::npos);
  p.series[0].y[0] = 0;
  EXPECT_THROW(render_svg(p), InvalidArgument);
}

// Linear axes over millions label every tick the same way (no "500000" beside "1e+06").
TEST(SvgPlot, LargeTickValuesShareOneForm) {
  LinePlot p;
  p.series.push_back({"s", {0, 2.5e6}, {0, 3e4}, {}, "#000", false});
  const std::string svg = render_svg(p);
  for (const char* label : {">0<", ">500k<", ">1M<", ">1.5M<", ">2M<", ">2.5M<", ">10k<", ">30k<"})
    EXPECT_NE(svg.find(label), std::string::npos) << label;
  EXPECT_EQ(svg.find("e+"), std::string::npos);
  EXPECT_EQ(svg.find(">500000<"), std::string::npos);
}

TEST(SvgPlot, LongSeriesNamesWidenThePictureNotCutTheLegend) {
  LinePlot p;
  p.series.push_back({"short", {1, 2}, {1, 2}, {}, "#000", false});
  EXPECT_EQ(render_svg(p).find("width=\"720\""), std::string(render_svg(p)).find("width="));
  p.series[0].name = std::string(100, 'x');
  const std::string svg = render_svg(p);
  const double width = std::stod(svg.substr(svg.find("width=\"") + 7));
  EXPECT_GE(width, 70 + (720 - 70 - 220) + 60 + 7 * 100);
}

}  // namespace
}  // namespace shoal
