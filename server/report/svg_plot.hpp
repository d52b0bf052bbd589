// Small static line plots as inline SVG for the printable reports (no script, prints as
// vectors). Axes with round-numbered ticks, one polyline per series, optional point markers.
#pragma once

#include <string>
#include <vector>

namespace bead::server {

struct PlotSeries {
  std::vector<double> x;
  std::vector<double> y;
  std::string label;
  std::string color = "#1f5fa8";
  bool dashed = false;
  bool markers = false;  // a dot at each point (sparse data such as per-session medians)
};

struct PlotConfig {
  std::string title;
  std::string x_label;
  std::string y_label;
  int width = 480;
  int height = 300;
  bool equal_scale = false;  // one metre is as long on both axes (paths)
  bool integer_x = false;    // x is a count (session number): whole-number ticks
};

// The SVG element; series with fewer than one finite point are left out, and a plot without
// any data says so.
std::string svg_line_plot(const PlotConfig& config, const std::vector<PlotSeries>& series);

// Tick values covering [lo, hi] at a step of 1, 2 or 5 times a power of ten, about `count`.
std::vector<double> nice_ticks(double lo, double hi, int count);

}  // namespace bead::server
