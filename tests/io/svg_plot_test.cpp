#include "io/svg_plot.h"

#include <gtest/gtest.h>

#include "kernels/error.h"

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

}  // namespace
}  // namespace shoal
