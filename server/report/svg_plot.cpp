#include "server/report/svg_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "server/report/html_text.hpp"

namespace bead::server {
namespace {

struct Range {
  double lo = std::numeric_limits<double>::infinity();
  double hi = -std::numeric_limits<double>::infinity();
  void add(double v) {
    if (!std::isfinite(v)) return;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  bool empty() const { return !(lo <= hi) || !std::isfinite(hi - lo); }
  // A margin of 4% on each side, so lines do not run along the frame.
  void pad() {
    if (hi - lo <= 1e-9 * std::max(1.0, std::abs(lo))) {
      const double half = std::max(std::abs(lo) * 0.05, 1e-3);
      lo -= half;
      hi += half;
    }
    const double margin = 0.04 * (hi - lo);
    lo -= margin;
    hi += margin;
  }
};

std::string num(double v, int decimals = 1) {
  char text[32];
  std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

// A tick label with no more decimals than the step needs.
std::string tick_label(double v, double step) {
  const int decimals = std::clamp(static_cast<int>(std::ceil(-std::log10(step) - 1e-9)), 0, 6);
  if (std::abs(v) < step * 1e-6) v = 0.0;
  return num(v, decimals);
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int count) {
  std::vector<double> ticks;
  if (!(hi > lo) || count < 1) return ticks;
  const double raw = (hi - lo) / count;
  const double power = std::pow(10.0, std::floor(std::log10(raw)));
  double step = power;
  for (const double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * power;
    if (step >= raw) break;
  }
  // Multiples of the step, so the ticks do not collect rounding errors; a bounded count, since
  // a step too small for the magnitude (1e4 + 4e-12) would not advance.
  const double first = std::ceil(lo / step - 1e-9);
  for (int i = 0; i <= 4 * count + 4; ++i) {
    const double t = (first + i) * step;
    if (t > hi + step * 1e-9) break;
    if (!ticks.empty() && t <= ticks.back()) break;
    ticks.push_back(t);
  }
  return ticks;
}

std::string svg_line_plot(const PlotConfig& c, const std::vector<PlotSeries>& series) {
  const double left = 62, right = 12, top = c.title.empty() ? 12 : 30, bottom = 44;
  const double w = c.width - left - right, h = c.height - top - bottom;
  Range xr, yr;
  for (const auto& s : series) {
    for (const double v : s.x) xr.add(v);
    for (const double v : s.y) yr.add(v);
  }
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" width=\"" +
                    std::to_string(c.width) + "\" height=\"" + std::to_string(c.height) +
                    "\" viewBox=\"0 0 " + std::to_string(c.width) + " " + std::to_string(c.height) +
                    "\" role=\"img\" aria-label=\"" + html_escape(c.title) + "\">";
  if (!c.title.empty())
    out += "<text x=\"" + num(left) + "\" y=\"18\" class=\"plot-title\">" + html_escape(c.title) +
           "</text>";
  if (xr.empty() || yr.empty()) {
    out += "<text x=\"" + num(left + w / 2) + "\" y=\"" + num(top + h / 2) +
           "\" text-anchor=\"middle\" class=\"plot-empty\">no data</text></svg>";
    return out;
  }
  if (c.integer_x) {
    xr.lo -= 0.5;
    xr.hi += 0.5;
  } else {
    xr.pad();
  }
  yr.pad();
  if (c.equal_scale) {
    // Widen the narrower range so a metre spans as many pixels on both axes.
    const double scale = std::max((xr.hi - xr.lo) / w, (yr.hi - yr.lo) / h);
    const double xm = (xr.lo + xr.hi) / 2, ym = (yr.lo + yr.hi) / 2;
    xr.lo = xm - scale * w / 2;
    xr.hi = xm + scale * w / 2;
    yr.lo = ym - scale * h / 2;
    yr.hi = ym + scale * h / 2;
  }
  auto px = [&](double x) { return left + (x - xr.lo) / (xr.hi - xr.lo) * w; };
  auto py = [&](double y) { return top + h - (y - yr.lo) / (yr.hi - yr.lo) * h; };

  out += "<rect x=\"" + num(left) + "\" y=\"" + num(top) + "\" width=\"" + num(w) + "\" height=\"" +
         num(h) + "\" fill=\"none\" stroke=\"#888\"/>";
  std::vector<double> xt = nice_ticks(xr.lo, xr.hi, 6);
  if (c.integer_x && (xt.size() < 2 || xt[1] - xt[0] < 1.0)) {
    xt.clear();
    for (double t = std::ceil(xr.lo); t <= xr.hi; t += 1.0) xt.push_back(t);
  }
  const double xstep = xt.size() > 1 ? xt[1] - xt[0] : 1.0;
  for (const double t : xt) {
    out += "<line x1=\"" + num(px(t)) + "\" x2=\"" + num(px(t)) + "\" y1=\"" + num(top) +
           "\" y2=\"" + num(top + h) + "\" stroke=\"#ddd\"/><text x=\"" + num(px(t)) + "\" y=\"" +
           num(top + h + 14) + "\" text-anchor=\"middle\" class=\"tick\">" + tick_label(t, xstep) +
           "</text>";
  }
  const auto yt = nice_ticks(yr.lo, yr.hi, 5);
  const double ystep = yt.size() > 1 ? yt[1] - yt[0] : 1.0;
  for (const double t : yt) {
    out += "<line x1=\"" + num(left) + "\" x2=\"" + num(left + w) + "\" y1=\"" + num(py(t)) +
           "\" y2=\"" + num(py(t)) + "\" stroke=\"#ddd\"/><text x=\"" + num(left - 4) + "\" y=\"" +
           num(py(t) + 4) + "\" text-anchor=\"end\" class=\"tick\">" + tick_label(t, ystep) +
           "</text>";
  }
  out += "<text x=\"" + num(left + w / 2) + "\" y=\"" + num(c.height - 6) +
         "\" text-anchor=\"middle\" class=\"axis\">" + html_escape(c.x_label) + "</text>";
  out += "<text transform=\"translate(14 " + num(top + h / 2) +
         ") rotate(-90)\" text-anchor=\"middle\" class=\"axis\">" + html_escape(c.y_label) +
         "</text>";

  double legend_x = left + 6;
  for (const auto& s : series) {
    std::string points;
    const std::size_t n = std::min(s.x.size(), s.y.size());
    std::string dots;
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i])) continue;
      points += num(px(s.x[i])) + "," + num(py(s.y[i])) + " ";
      if (s.markers)
        dots += "<circle cx=\"" + num(px(s.x[i])) + "\" cy=\"" + num(py(s.y[i])) +
                "\" r=\"3\" fill=\"" + s.color + "\"/>";
    }
    if (points.empty()) continue;
    out += "<polyline fill=\"none\" stroke=\"" + s.color + "\" stroke-width=\"1.5\"" +
           (s.dashed ? " stroke-dasharray=\"5 3\"" : "") + " points=\"" + points + "\"/>" + dots;
    if (!s.label.empty()) {
      out += "<line x1=\"" + num(legend_x) + "\" x2=\"" + num(legend_x + 16) + "\" y1=\"" +
             num(top + 10) + "\" y2=\"" + num(top + 10) + "\" stroke=\"" + s.color +
             "\" stroke-width=\"2\"" + (s.dashed ? " stroke-dasharray=\"5 3\"" : "") +
             "/><text x=\"" + num(legend_x + 20) + "\" y=\"" + num(top + 14) +
             "\" class=\"legend\">" + html_escape(s.label) + "</text>";
      legend_x += 30 + 6.5 * static_cast<double>(s.label.size());
    }
  }
  out += "</svg>";
  return out;
}

}  // namespace bead::server
