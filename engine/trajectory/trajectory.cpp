#include "engine/trajectory/trajectory.hpp"

#include <algorithm>
#include <boost/math/quadrature/gauss.hpp>
#include <cmath>

#include "engine/trajectory/trajectory_compiler.hpp"

namespace bead::engine {
namespace {

using Gauss12 = boost::math::quadrature::gauss<double, 12>;
constexpr int kPathLengthPiecesPerInterval = 16;

TrajectorySegment resting_at(const Eigen::Vector3d& p) {
  TrajectorySegment s;
  s.from = p;
  s.to = p;
  return s;
}

}  // namespace

Trajectory::Trajectory() : Trajectory(std::vector<TrajectorySegment>{resting_at({0, 0, 0})}) {}

Trajectory::Trajectory(std::vector<TrajectorySegment> segments) : segments_(std::move(segments)) {
  for (const auto& s : segments_) duration_s_ = std::max(duration_s_, s.start_s + s.duration_s);
  // Later components add nothing at their own start, so the path starts where the first does.
  start_ = segments_[0].from;
  end_ = at(duration_s_).position;
}

Result<Trajectory> Trajectory::build(const TrajectorySpec& spec, const std::string& path) {
  auto segments = compile_trajectory(spec, path);
  if (!segments) return segments.error();
  return Trajectory(std::move(*segments));
}

Trajectory Trajectory::min_jerk(const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                                double duration_s) {
  TrajectorySegment s;
  s.from = from;
  s.to = to;
  s.duration_s = std::isfinite(duration_s) ? std::max(duration_s, 0.0) : 0.0;
  s.time_map = TimeMap(TimeMapSpec{}, s.duration_s);
  return Trajectory(std::vector<TrajectorySegment>{std::move(s)});
}

void Trajectory::add_component(const TrajectorySegment& s, double t_s, TrajectoryPoint& sum) {
  if (t_s < s.start_s) return;
  const TrajectoryPoint q = s.at_local(t_s - s.start_s);
  sum.position += q.position - s.from;
  sum.velocity += q.velocity;
  sum.acceleration += q.acceleration;
  sum.jerk += q.jerk;
}

TrajectoryPoint Trajectory::at_tau(const TauState& tau) const {
  return segments_[0].at_tau(tau);
}

double Trajectory::jerk_cost() const {
  const std::vector<double> cuts = breakpoints();
  double cost = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    cost += Gauss12::integrate([this](double t) { return at(t).jerk.squaredNorm(); }, cuts[i],
                               cuts[i + 1]);
  }
  return cost;
}

double Trajectory::path_length_m() const {
  const std::vector<double> cuts = breakpoints();
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < cuts.size(); ++i) {
    const double piece = (cuts[i + 1] - cuts[i]) / kPathLengthPiecesPerInterval;
    for (int k = 0; k < kPathLengthPiecesPerInterval; ++k) {
      const double a = cuts[i] + k * piece;
      length +=
          Gauss12::integrate([this](double t) { return at(t).velocity.norm(); }, a, a + piece);
    }
  }
  return length;
}

std::vector<double> Trajectory::breakpoints() const {
  std::vector<double> cuts{0.0, duration_s_};
  for (const auto& s : segments_) {
    cuts.push_back(s.start_s);
    cuts.push_back(s.start_s + s.duration_s);
  }
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  return cuts;
}

}  // namespace bead::engine
