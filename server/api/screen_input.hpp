// A patient screen's frames (docs/api.md "Patient screens"): {"type": "input", "seq": N,
// "force_n": [fx, fy, fz]}, the person's push on the simulated patient's hand in the robot's
// frame, in newtons, and {"type": "ping", "seq": N}, answered at once with a pong (the round
// trip of the socket alone). Read on the io thread of the screen's socket, so nothing here waits.
#pragma once

#include <Eigen/Core>
#include <chrono>
#include <cstdint>
#include <string_view>

#include "engine/core/result.hpp"

namespace bead::server {

struct ScreenFrame {
  bool ping = false;  // a ping: no force
  std::int64_t seq = 0;
  Eigen::Vector3d force_n = Eigen::Vector3d::Zero();
};

// The frame, or an error naming the field ("force_n" for a non-finite force); frames longer
// than kMaxInputFrameBytes are refused before they are parsed.
inline constexpr std::size_t kMaxInputFrameBytes = 512;
engine::Result<ScreenFrame> parse_screen_frame(std::string_view text);

// At most `rate_per_s` frames a second on average, `burst` at once (a token bucket); the
// frames beyond are refused and counted. One per socket, used by its io thread only.
class InputRateLimit {
 public:
  explicit InputRateLimit(double rate_per_s = 250.0, double burst = 50.0)
      : rate_per_s_(rate_per_s), burst_(burst), tokens_(burst) {}
  bool allow(std::chrono::steady_clock::time_point now);
  std::uint64_t refused() const { return refused_; }

 private:
  double rate_per_s_;
  double burst_;
  double tokens_;
  std::chrono::steady_clock::time_point last_{};
  std::uint64_t refused_ = 0;
};

}  // namespace bead::server
