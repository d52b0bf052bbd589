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
  // Appended piece by piece: GCC 12 at -O3 warns (-Wrestrict, a false positive) on a chain of
  // operator+ that starts with a literal.
  std::string text = "[";
  for (int i = 0; i < 3; ++i) {
    if (i > 0) text += ", ";
    text += fixed_text(p[i], 3);
  }
  text += ']';
  return text;
}

}  // namespace bead::engine
