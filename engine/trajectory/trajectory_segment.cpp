#include "engine/trajectory/trajectory_segment.hpp"

namespace bead::engine {

void TrajectorySegment::add_lift(const TauState& tau, TrajectoryPoint& p) const {
  const Derivatives lift = through_time_map(lift_shape(tau.tau), tau);
  p.position.z() += height_m * lift.value;
  p.velocity.z() += height_m * lift.d1;
  p.acceleration.z() += height_m * lift.d2;
  p.jerk.z() += height_m * lift.d3;
}

TrajectoryPoint TrajectorySegment::quintic_at_tau(const TauState& tau) const {
  // The quintic lives in t' = (tau + 1) d / 2; its tau derivatives carry (d/2)^n.
  const double half = 0.5 * quintic.duration_s();
  const TrajectoryPoint q = quintic.at((tau.tau + 1.0) * half);
  const double r1 = tau.rate * half;
  const double r2 = tau.rate2 * half;
  const double r3 = tau.rate3 * half;
  TrajectoryPoint p;
  p.position = q.position;
  p.velocity = q.velocity * r1;
  p.acceleration = q.acceleration * (r1 * r1) + q.velocity * r2;
  p.jerk = q.jerk * (r1 * r1 * r1) + q.acceleration * (3.0 * r1 * r2) + q.velocity * r3;
  return p;
}

}  // namespace bead::engine
