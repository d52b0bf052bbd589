#include "engine/trajectory/min_jerk.hpp"

#include <limits>

namespace bead::engine {

TrajectoryPoint MinJerk::at(double t_s) const {
  TrajectoryPoint p;
  const double tf = duration_s;
  // A non-positive (or NaN) duration degenerates to a step at t = 0.
  if (!(tf > 0.0)) {
    p.position = t_s < 0.0 ? from : to;
    return p;
  }
  if (t_s <= 0.0) {
    p.position = from;
    return p;
  }
  if (t_s >= tf) {
    p.position = to;
    return p;
  }

  // Fligge eq 3 in normalised time e = t / tf: x = x0 + (xf - x0) s(e) with
  // s = 10 e^3 - 15 e^4 + 6 e^5. The derivatives are written in factored form so that they are
  // exactly zero at e = 0 and e = 1.
  const double e = t_s / tf;
  const double u = 1.0 - e;
  const double s = e * e * e * (10.0 + e * (-15.0 + 6.0 * e));
  const double ds = 30.0 * e * e * u * u;
  const double dds = 60.0 * e * u * (1.0 - 2.0 * e);
  const double ddds = 60.0 * (1.0 - 6.0 * e + 6.0 * e * e);

  const Eigen::Vector3d d = to - from;
  // Blend rather than from + s d: exact at s = 0, s = 1 and at the midpoint (s = 1/2).
  p.position = (1.0 - s) * from + s * to;
  p.velocity = d * (ds / tf);
  p.acceleration = d * (dds / (tf * tf));
  p.jerk = d * (ddds / (tf * tf * tf));
  return p;
}

double MinJerk::jerk_cost() const {
  // integral_0^tf |d|^2 s'''(e)^2 / tf^6 dt = |d|^2 / tf^5 * integral_0^1 (60 (1 - 6e + 6e^2))^2 de
  // = 3600 * 1/5 * |d|^2 / tf^5 = 720 |d|^2 / tf^5.
  const double d2 = (to - from).squaredNorm();
  if (d2 == 0.0) return 0.0;
  if (!(duration_s > 0.0)) return std::numeric_limits<double>::infinity();
  const double tf = duration_s;
  return 720.0 * d2 / (tf * tf * tf * tf * tf);
}

}  // namespace bead::engine
