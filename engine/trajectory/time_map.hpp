#pragma once

#include <string>

#include "engine/core/result.hpp"

namespace bead::engine {

// How plan time t in [0, duration] maps to the trajectory parameter tau in [-1, 1]
// (Amirabdollahian section VI).
enum class TimeMapKind {
  linear,     // eq 23
  quadratic,  // eqs 24-27
  progress,   // tau advanced by the caller ("unlimited time" active mode)
};

struct TimeMapSpec {
  TimeMapKind kind = TimeMapKind::linear;
  double b_per_s = 0.0;  // quadratic only: d tau / dt at t = 0
};

// tau and its first three time derivatives at one instant.
struct TauState {
  double tau = -1.0;
  double rate = 0.0;   // d tau / dt
  double rate2 = 0.0;  // d^2 tau / dt^2
  double rate3 = 0.0;  // d^3 tau / dt^3
};

// A time map compiled for one movement of `duration_s`: tau(t) with its derivatives. On the
// closed interval [0, d] tau follows the map (so the boundary samples carry the boundary
// derivatives); before it tau rests at -1, after it at +1. A zero or negative duration is a step
// at t = 0. A progress map is timed like the linear one here: that is its nominal pace, used for
// previews, sampling and jerk cost; the live caller supplies its own TauState instead.
class TimeMap {
 public:
  TimeMap() = default;
  TimeMap(const TimeMapSpec& spec, double duration_s);

  TauState at(double t_s) const {
    TauState s;
    if (!(t_s >= 0.0)) return s;  // before the start, and NaN
    if (t_s > duration_s_ || !(duration_s_ > 0.0)) {
      s.tau = 1.0;
      return s;
    }
    // Exactly +1 at the end, whatever the rounding of the polynomial.
    s.tau = t_s == duration_s_ ? 1.0 : (a_ * t_s + b_) * t_s - 1.0;
    s.rate = 2.0 * a_ * t_s + b_;
    s.rate2 = 2.0 * a_;
    return s;
  }
  double duration_s() const { return duration_s_; }
  bool linear() const { return a_ == 0.0; }
  double inverse_duration() const { return 0.5 * b_; }

 private:
  double duration_s_ = 0.0;
  // tau = (a t + b) t - 1 on [0, d]: linear has a = 0, b = 2 / d.
  double a_ = 0.0;
  double b_ = 0.0;
};

// The quadratic map is monotonic on [0, d] only for 0 <= b <= 4 / d (tau'(d) = 4/d - b).
double max_quadratic_b_per_s(double duration_s);

// Checks the map against its movement's duration; `path` names the map ("time_map").
Status check_time_map(const TimeMapSpec& map, double duration_s, const std::string& path);

const char* to_string(TimeMapKind kind);

}  // namespace bead::engine
