#include "engine/analysis/min_jerk_fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "engine/analysis/polyline_distance.hpp"
#include "engine/trajectory/quintic.hpp"

namespace bead::engine {
namespace {

// Velocity and acceleration at sample k from a least-squares parabola through the samples within
// kWindowS of it: differencing twice would turn 0.01 mm of noise into metres per second squared.
constexpr double kWindowS = 0.025;

BoundaryState measured_state(const SampledPath& path, std::size_t k) {
  const auto half = static_cast<std::ptrdiff_t>(std::max(2.0, std::round(kWindowS / path.dt_s)));
  const auto n = static_cast<std::ptrdiff_t>(path.positions.size());
  const std::ptrdiff_t lo = std::max<std::ptrdiff_t>(0, static_cast<std::ptrdiff_t>(k) - half);
  const std::ptrdiff_t hi = std::min<std::ptrdiff_t>(n - 1, static_cast<std::ptrdiff_t>(k) + half);
  Eigen::MatrixXd a(hi - lo + 1, 3);
  Eigen::MatrixXd b(hi - lo + 1, 3);
  for (std::ptrdiff_t i = lo; i <= hi; ++i) {
    const double tau = static_cast<double>(i - static_cast<std::ptrdiff_t>(k)) * path.dt_s;
    a.row(i - lo) << 1.0, tau, tau * tau;
    b.row(i - lo) = path.positions[static_cast<std::size_t>(i)].transpose();
  }
  const Eigen::MatrixXd c = a.colPivHouseholderQr().solve(b);  // rows: p, v, a / 2
  return BoundaryState{path.positions[k], c.row(1).transpose(), 2.0 * c.row(2).transpose()};
}

}  // namespace

MinJerkFit fit_min_jerk(const SampledPath& path, std::size_t from, std::size_t to) {
  MinJerkFit fit;
  if (to <= from || to >= path.positions.size()) return fit;
  const BoundaryState start = measured_state(path, from);
  const BoundaryState end = measured_state(path, to);
  fit.model = Quintic(start, end, static_cast<double>(to - from) * path.dt_s);
  const Quintic& model = fit.model;
  std::vector<Eigen::Vector3d> m(to - from + 1);
  for (std::size_t k = from; k <= to; ++k)
    m[k - from] = model.at(static_cast<double>(k - from) * path.dt_s).position;
  PolylineDistance to_model_path(m);
  double previous_time = (path.positions[from] - m[0]).norm();
  double previous_path = to_model_path.next(path.positions[from]);
  for (std::size_t k = from + 1; k <= to; ++k) {
    const double along = (m[k - from] - m[k - from - 1]).norm();
    const double time_matched = (path.positions[k] - m[k - from]).norm();
    const double path_matched = to_model_path.next(path.positions[k]);
    fit.residual_area_m2 += 0.5 * (previous_time + time_matched) * along;
    fit.path_residual_area_m2 += 0.5 * (previous_path + path_matched) * along;
    fit.max_distance_m = std::max(fit.max_distance_m, time_matched);
    previous_time = time_matched;
    previous_path = path_matched;
  }
  fit.adequate = fit.residual_area_m2 < MinJerkFit::kAdequateAreaM2;
  fit.path_adequate = fit.path_residual_area_m2 < MinJerkFit::kAdequateAreaM2;
  return fit;
}

}  // namespace bead::engine
