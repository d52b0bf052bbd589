#include "engine/trajectory/time_map.hpp"

#include <cmath>

#include "engine/core/number_text.hpp"

namespace bead::engine {

TimeMap::TimeMap(const TimeMapSpec& spec, double duration_s) : duration_s_(duration_s) {
  if (!(duration_s > 0.0)) return;
  if (spec.kind == TimeMapKind::quadratic) {
    // eq 24 tau = a t^2 + b t + c with eq 26 c = -1 and eq 27 a = 2/d^2 - b/d.
    b_ = spec.b_per_s;
    a_ = 2.0 / (duration_s * duration_s) - b_ / duration_s;
  } else {
    // eq 23: tau = 1 + 2 / (t_end - t_start) * (t - t_end) with t_start = 0, t_end = d,
    // i.e. tau = (2 / d) t - 1.
    b_ = 2.0 / duration_s;
  }
}

double max_quadratic_b_per_s(double duration_s) {
  return 4.0 / duration_s;
}

Status check_time_map(const TimeMapSpec& map, double duration_s, const std::string& path) {
  if (map.kind != TimeMapKind::quadratic) return Ok{};
  const std::string field = path + ".b_per_s";
  if (!std::isfinite(map.b_per_s)) return invalid(field, field + " must be a finite number");
  const double max_b = max_quadratic_b_per_s(duration_s);
  if (map.b_per_s < 0.0 || map.b_per_s > max_b) {
    return invalid(field, field + ": " + number_text(map.b_per_s) + " is outside [0, " +
                              number_text(max_b) + "] for duration_s " + number_text(duration_s) +
                              " (tau must be monotonic)");
  }
  return Ok{};
}

const char* to_string(TimeMapKind kind) {
  switch (kind) {
    case TimeMapKind::linear:
      return "linear";
    case TimeMapKind::quadratic:
      return "quadratic";
    case TimeMapKind::progress:
      return "progress";
  }
  return "linear";
}

}  // namespace bead::engine
