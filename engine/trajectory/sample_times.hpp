#pragma once

#include <cstddef>
#include <string>

#include "engine/core/result.hpp"

namespace bead::engine {

// Uniform sample times over [0, duration]: t_i = i / rate for i = 0..floor(duration * rate), and
// the end itself when that grid does not land on it, so both ends are always sampled.
class SampleTimes {
 public:
  static constexpr std::size_t kMaxSamples = 10'000'000;

  // Fails (naming `rate_field`) on a rate that is not a positive finite number or that would give
  // more than `max_samples` samples.
  static Result<SampleTimes> make(double duration_s, double rate_hz, const std::string& rate_field,
                                  std::size_t max_samples = kMaxSamples);

  std::size_t size() const { return count_; }
  double operator[](std::size_t i) const {
    return i + 1 == count_ ? duration_s_ : static_cast<double>(i) / rate_hz_;
  }

 private:
  SampleTimes(double duration_s, double rate_hz, std::size_t count)
      : duration_s_(duration_s), rate_hz_(rate_hz), count_(count) {}

  double duration_s_;
  double rate_hz_;
  std::size_t count_;
};

}  // namespace bead::engine
