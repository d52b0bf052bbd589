#include "engine/therapy/live_setting.hpp"

#include <algorithm>
#include <cmath>

namespace bead::engine {
namespace {

constexpr std::uint64_t kUserBits = 39;
constexpr std::uint64_t kValueBits = 17;  // 0..10000
constexpr double kScale = 10000.0;

}  // namespace

void LiveSetting::request(double value_0_1, std::int64_t by_user) {
  const double a = std::isfinite(value_0_1) ? std::clamp(value_0_1, 0.0, 1.0) : 1.0;
  const auto value = static_cast<std::uint64_t>(std::llround(a * kScale));
  const std::uint64_t user =
      static_cast<std::uint64_t>(std::max<std::int64_t>(by_user, 0)) & ((1ULL << kUserBits) - 1);
  // The count is never 0 in a written word, so a word of 0 is "nothing written yet".
  const std::uint64_t count = count_.fetch_add(1) % 255 + 1;
  const std::uint64_t word = (count << (kUserBits + kValueBits)) | (value << kUserBits) | user;
  word_.store(word, std::memory_order_release);
}

std::optional<LiveSetting::Change> LiveSetting::take(std::uint64_t& seen) const {
  const std::uint64_t word = word_.load(std::memory_order_acquire);
  if (word == seen) return std::nullopt;
  seen = word;
  Change c;
  c.by_user = static_cast<std::int64_t>(word & ((1ULL << kUserBits) - 1));
  c.value = static_cast<double>((word >> kUserBits) & ((1ULL << kValueBits) - 1)) / kScale;
  return c;
}

}  // namespace bead::engine
