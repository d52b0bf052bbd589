#include "server/report/svg_plot.hpp"

#include <gtest/gtest.h>

#include <limits>

namespace bead::server {
namespace {

TEST(SvgPlot, NiceTicksAreRoundAndCoverTheRange) {
  const auto unit = nice_ticks(0.0, 1.0, 5);
  ASSERT_EQ(unit.size(), 6u);
  for (std::size_t i = 0; i < unit.size(); ++i)
    EXPECT_NEAR(unit[i], 0.2 * static_cast<double>(i), 1e-12);
  const auto t = nice_ticks(-0.013, 0.12, 6);
  ASSERT_GE(t.size(), 3u);
  EXPECT_NEAR(t[1] - t[0], 0.05, 1e-12);  // the first of 1, 2, 5 x 0.01 not below 0.133 / 6
  EXPECT_GE(t.front(), -0.013);
  EXPECT_LE(t.back(), 0.12 + 1e-12);
  EXPECT_TRUE(nice_ticks(1.0, 1.0, 5).empty());
}

TEST(SvgPlot, TicksEndForStepsTooSmallForTheMagnitude) {
  // 1e4 + k * 1e-12 does not change for small k: the ticks must still end.
  EXPECT_LE(nice_ticks(10000.0, 10000.0 + 4e-12, 5).size(), 24u);
  PlotSeries close;
  close.x = {0, 1};
  close.y = {10000.0, 10000.000000000004};
  EXPECT_NE(svg_line_plot({"t", "x", "y"}, {close}).find("<polyline"), std::string::npos);
  PlotSeries huge;
  huge.x = {0, 1};
  huge.y = {-1e308, 1e308};
  const std::string svg = svg_line_plot({"t", "x", "y"}, {huge});
  EXPECT_EQ(svg.find("nan"), std::string::npos) << svg;
}

TEST(SvgPlot, DrawsEachSeriesAndEscapesText) {
  PlotSeries a;
  a.x = {0, 1, 2};
  a.y = {0, 1, std::numeric_limits<double>::quiet_NaN()};
  a.label = "hand <1>";
  PlotSeries b = a;
  b.dashed = true;
  b.markers = true;
  b.label = "";
  const std::string svg = svg_line_plot({"Speed & path", "t (s)", "v (m/s)"}, {a, b});
  EXPECT_EQ(svg.rfind("<svg", 0), 0u);
  EXPECT_NE(svg.find("Speed &amp; path"), std::string::npos);
  EXPECT_NE(svg.find("hand &lt;1&gt;"), std::string::npos);
  EXPECT_EQ(svg.find("<1>"), std::string::npos);
  std::size_t polylines = 0;
  for (auto p = svg.find("<polyline"); p != std::string::npos; p = svg.find("<polyline", p + 1))
    ++polylines;
  EXPECT_EQ(polylines, 2u);
  std::size_t dots = 0;
  for (auto p = svg.find("<circle"); p != std::string::npos; p = svg.find("<circle", p + 1)) ++dots;
  EXPECT_EQ(dots, 2u) << "the NaN point is left out";
}

TEST(SvgPlot, SaysSoWhenThereIsNoData) {
  const std::string svg = svg_line_plot({"Empty", "x", "y"}, {PlotSeries{}});
  EXPECT_NE(svg.find("no data"), std::string::npos);
  EXPECT_EQ(svg.find("<polyline"), std::string::npos);
}

}  // namespace
}  // namespace bead::server
