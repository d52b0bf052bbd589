#include "engine/trajectory/quintic.hpp"

namespace bead::engine {

Quintic::Quintic(const BoundaryState& from, const BoundaryState& to, double duration_s)
    : duration_s_(duration_s) {
  const double d = duration_s;
  const double d2 = d * d;
  const double d3 = d2 * d;
  const double d4 = d3 * d;
  const double d5 = d4 * d;
  // Fligge eq 6.
  a_[0] = from.p;
  a_[1] = from.v;
  a_[2] = 0.5 * from.a;
  a_[3] = (-10.0 / d3) * from.p - (6.0 / d2) * from.v - (1.5 / d) * from.a + (10.0 / d3) * to.p -
          (4.0 / d2) * to.v + (0.5 / d) * to.a;
  a_[4] = (15.0 / d4) * from.p + (8.0 / d3) * from.v + (1.5 / d2) * from.a - (15.0 / d4) * to.p +
          (7.0 / d3) * to.v - (1.0 / d2) * to.a;
  a_[5] = (-6.0 / d5) * from.p - (3.0 / d4) * from.v - (0.5 / d3) * from.a + (6.0 / d5) * to.p -
          (3.0 / d4) * to.v + (0.5 / d3) * to.a;
}

TrajectoryPoint Quintic::at(double t) const {
  TrajectoryPoint p;
  p.position = a_[0] + t * (a_[1] + t * (a_[2] + t * (a_[3] + t * (a_[4] + t * a_[5]))));
  p.velocity = a_[1] + t * (2.0 * a_[2] + t * (3.0 * a_[3] + t * (4.0 * a_[4] + t * 5.0 * a_[5])));
  p.acceleration = 2.0 * a_[2] + t * (6.0 * a_[3] + t * (12.0 * a_[4] + t * 20.0 * a_[5]));
  p.jerk = 6.0 * a_[3] + t * (24.0 * a_[4] + t * 60.0 * a_[5]);
  return p;
}

}  // namespace bead::engine
