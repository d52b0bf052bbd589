#include "engine/trajectory/sample_times.hpp"

#include <cmath>

#include "engine/core/number_text.hpp"

namespace bead::engine {

Result<SampleTimes> SampleTimes::make(double duration_s, double rate_hz,
                                      const std::string& rate_field, std::size_t max_samples) {
  if (!std::isfinite(rate_hz) || !(rate_hz > 0.0)) {
    return invalid(rate_field, rate_field + ": " + number_text(rate_hz) +
                                   " must be a positive number of samples per second");
  }
  const double intervals = duration_s * rate_hz;
  // The grid lands on the end when duration * rate is a whole number, to rounding.
  const double whole = std::floor(intervals + 1e-9);
  const bool on_grid = std::abs(intervals - whole) <= 1e-9 * std::max(1.0, intervals);
  const double count = whole + (on_grid ? 1.0 : 2.0);
  if (!(count <= static_cast<double>(max_samples))) {
    return invalid(rate_field, rate_field + ": " + number_text(rate_hz) + " Hz over " +
                                   number_text(duration_s) + " s would give " + number_text(count) +
                                   " samples, more than the limit of " +
                                   std::to_string(max_samples));
  }
  return SampleTimes(duration_s, rate_hz, static_cast<std::size_t>(count));
}

}  // namespace bead::engine
