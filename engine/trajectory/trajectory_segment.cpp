#include "engine/trajectory/trajectory_segment.hpp"

namespace bead::engine {
namespace {

void add_scaled(TrajectoryPoint& p, const Eigen::Vector3d& direction, const Derivatives& f) {
  p.velocity += f.d1 * direction;
  p.acceleration += f.d2 * direction;
  p.jerk += f.d3 * direction;
}

}  // namespace

TrajectoryPoint TrajectorySegment::at_tau(const TauState& tau) const {
  TrajectoryPoint p;
  switch (shape) {
    case Shape::min_jerk:
    case Shape::tau7:
    case Shape::up_and_over: {
      const Derivatives s = through_time_map(
          shape == Shape::min_jerk ? min_jerk_shape(tau.tau) : tau7.at(tau.tau), tau);
      // Blend rather than from + s (to - from): exact at s = 0 and s = 1.
      p.position = (1.0 - s.value) * from + s.value * to;
      add_scaled(p, to - from, s);
      if (shape == Shape::up_and_over) {
        const Derivatives lift = through_time_map(lift_shape(tau.tau), tau);
        p.position.z() += height_m * lift.value;
        add_scaled(p, Eigen::Vector3d(0.0, 0.0, height_m), lift);
      }
      return p;
    }
    case Shape::quintic: {
      // The quintic lives in t' = (tau + 1) d / 2; its tau derivatives carry (d/2)^n.
      const double half = 0.5 * quintic.duration_s();
      const TrajectoryPoint q = quintic.at((tau.tau + 1.0) * half);
      const TauState scaled{tau.tau, tau.rate * half, tau.rate2 * half, tau.rate3 * half};
      const double r2 = scaled.rate * scaled.rate;
      p.position = q.position;
      p.velocity = q.velocity * scaled.rate;
      p.acceleration = q.acceleration * r2 + q.velocity * scaled.rate2;
      p.jerk = q.jerk * (r2 * scaled.rate) + q.acceleration * (3.0 * scaled.rate * scaled.rate2) +
               q.velocity * scaled.rate3;
      return p;
    }
  }
  return p;
}

}  // namespace bead::engine
