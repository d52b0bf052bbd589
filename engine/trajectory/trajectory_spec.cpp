#include "engine/trajectory/trajectory_spec.hpp"

#include <array>
#include <utility>

namespace bead::engine {
namespace {

constexpr std::array<std::pair<TrajectoryKind, std::string_view>, 5> kNames{{
    {TrajectoryKind::min_jerk, "min_jerk"},
    {TrajectoryKind::quintic, "quintic"},
    {TrajectoryKind::tau7, "tau7"},
    {TrajectoryKind::up_and_over, "up_and_over"},
    {TrajectoryKind::superposition, "superposition"},
}};

}  // namespace

const char* to_string(TrajectoryKind kind) {
  for (const auto& [k, name] : kNames)
    if (k == kind) return name.data();
  return "min_jerk";
}

bool trajectory_kind_from_string(std::string_view text, TrajectoryKind& kind) {
  for (const auto& [k, name] : kNames) {
    if (name == text) {
      kind = k;
      return true;
    }
  }
  return false;
}

}  // namespace bead::engine
