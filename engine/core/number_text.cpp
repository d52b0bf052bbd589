#include "engine/core/number_text.hpp"

#include <charconv>
#include <cstdio>

namespace bead::engine {

std::string number_text(double value) {
  char buffer[32];
  const auto [end, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);
  if (ec != std::errc()) return "?";
  return std::string(buffer, end);
}

std::string fixed_text(double value, int digits) {
  char text[48];
  std::snprintf(text, sizeof text, "%.*f", digits, value);
  return text;
}

std::string point_text(const Eigen::Vector3d& p) {
  return "[" + fixed_text(p.x(), 3) + ", " + fixed_text(p.y(), 3) + ", " + fixed_text(p.z(), 3) +
         "]";
}

}  // namespace bead::engine
