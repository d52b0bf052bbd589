#pragma once

// The values the patients table allows in its choice columns (the table's CHECKs say the same):
// the store refuses others, and the API's readers offer these.

#include <string_view>
#include <vector>

namespace bead::db {

inline const std::vector<std::string_view>& affected_sides() {
  static const std::vector<std::string_view> kSides = {"left", "right", "both", "unknown"};
  return kSides;
}

inline const std::vector<std::string_view>& dominant_hands() {
  static const std::vector<std::string_view> kHands = {"left", "right", "ambidextrous", "unknown"};
  return kHands;
}

}  // namespace bead::db
