#include "server/report/plan_picture.hpp"

#include <cmath>
#include <cstdio>
#include <numbers>

#include "server/report/html_text.hpp"

namespace bead::server {
namespace {

// Each view spans this much of the workspace around its centre, metres.
constexpr double kHalfSpanM = 0.3;
constexpr double kViewPx = 120.0;
constexpr double kGapPx = 12.0;
constexpr double kPathRateHz = 25.0;

// A view: which coordinate runs right and which up the page, and where it is drawn.
struct View {
  int right;  // 0 x, 1 y, 2 z
  int up;
  double left_px;
  const char* label;
};

std::string picture_number(double v) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", v);
  return text;
}

double px_right(const View& v, const Eigen::Vector3d& p) {
  return v.left_px + (p[v.right] / kHalfSpanM + 1.0) * 0.5 * kViewPx;
}
double px_up(const View& v, const Eigen::Vector3d& p) {
  return (1.0 - p[v.up] / kHalfSpanM) * 0.5 * kViewPx;
}

std::string point_attr(const View& v, const Eigen::Vector3d& p) {
  return picture_number(px_right(v, p)) + "," + picture_number(px_up(v, p));
}

// The reach's outline in the view's plane through its centre.
std::string reach_outline(const View& v, const engine::ReachWorkspace& reach) {
  std::string points;
  constexpr int kSteps = 72;
  for (int i = 0; i < kSteps; ++i) {
    const double a = 2.0 * std::numbers::pi * i / kSteps;
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d[v.right] = std::cos(a);
    d[v.up] = std::sin(a);
    points += point_attr(v, reach.centre + reach.reach_along(d) * d) + " ";
  }
  return "<polygon class=\"reach\" points=\"" + points +
         "\" fill=\"#e8f1fb\" stroke=\"#7aa7d6\" stroke-dasharray=\"3 2\"/>";
}

std::string path_line(const View& v, const engine::Trajectory& path, bool faint) {
  std::string points;
  const double duration = path.duration_s();
  const int n = std::max(2, static_cast<int>(duration * kPathRateHz));
  for (int i = 0; i <= n; ++i) points += point_attr(v, path.at(duration * i / n).position) + " ";
  return std::string("<polyline fill=\"none\" stroke=\"") + (faint ? "#b0b8c4" : "#1f5fa8") +
         "\" stroke-width=\"" + (faint ? "1" : "1.6") + "\" points=\"" + points + "\"/>";
}

std::string view_svg(const View& v, const engine::MovementSchedule& schedule,
                     const engine::ReachWorkspace* reach) {
  std::string out = "<g><rect x=\"" + picture_number(v.left_px) + "\" y=\"0\" width=\"" +
                    picture_number(kViewPx) + "\" height=\"" + picture_number(kViewPx) +
                    "\" fill=\"#fbfcfe\" stroke=\"#d5dbe3\"/>";
  if (reach != nullptr) out += reach_outline(v, *reach);
  for (const engine::Movement& m : schedule.movements) {
    if (m.offered_paths.empty()) {
      out += path_line(v, m.path, m.is_return);
    } else {
      for (const auto& offered : m.offered_paths) out += path_line(v, offered, false);
    }
    for (std::size_t i = 0; i < m.option_count(); ++i) {
      if (m.is_return) continue;
      out += "<circle cx=\"" + picture_number(px_right(v, m.option(i))) + "\" cy=\"" +
             picture_number(px_up(v, m.option(i))) +
             "\" r=\"4\" fill=\"none\" stroke=\"#c2410c\" stroke-width=\"1.5\"/>";
    }
  }
  out += "<circle cx=\"" + picture_number(px_right(v, schedule.home)) + "\" cy=\"" +
         picture_number(px_up(v, schedule.home)) + "\" r=\"3\" fill=\"#1f2937\"/>";
  out += "<text x=\"" + picture_number(v.left_px + 4) + "\" y=\"" + picture_number(kViewPx - 4) +
         "\" font-size=\"9\" fill=\"#52606d\">" + v.label + "</text></g>";
  return out;
}

}  // namespace

std::string plan_picture_svg(const engine::MovementSchedule& schedule,
                             const engine::ReachWorkspace* reach, const std::string& title) {
  // Top: y to the right, x up; side: x to the right, z up.
  const View top{1, 0, 0.0, "from above"};
  const View side{0, 2, kViewPx + kGapPx, "from the side"};
  const double width = 2 * kViewPx + kGapPx;
  return "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"0 0 " + picture_number(width) + " " +
         picture_number(kViewPx) + "\" width=\"" + picture_number(width) + "\" height=\"" +
         picture_number(kViewPx) + "\" role=\"img\"><title>" + html_escape(title) + "</title>" +
         view_svg(top, schedule, reach) + view_svg(side, schedule, reach) + "</svg>";
}

}  // namespace bead::server
