#include "engine/therapy/plan.hpp"

#include <array>

namespace bead::engine {
namespace {

constexpr std::array<std::string_view, 5> kKindNames = {"point_to_point", "up_and_over",
                                                        "superposition", "fork", "intercept"};
constexpr std::array<std::string_view, 3> kModeNames = {"passive", "active_assisted", "active"};

template <typename Enum, std::size_t N>
bool from_name(const std::array<std::string_view, N>& names, std::string_view text, Enum& out) {
  for (std::size_t i = 0; i < N; ++i) {
    if (names[i] == text) {
      out = static_cast<Enum>(i);
      return true;
    }
  }
  return false;
}

}  // namespace

std::string_view to_string(ExerciseKind kind) {
  return kKindNames[static_cast<std::size_t>(kind)];
}
std::string_view to_string(TherapyMode mode) {
  return kModeNames[static_cast<std::size_t>(mode)];
}
bool exercise_kind_from_string(std::string_view text, ExerciseKind& kind) {
  return from_name(kKindNames, text, kind);
}
bool therapy_mode_from_string(std::string_view text, TherapyMode& mode) {
  return from_name(kModeNames, text, mode);
}

}  // namespace bead::engine
