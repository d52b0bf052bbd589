#include "engine/therapy/sample.hpp"

#include <array>

namespace bead::engine {

std::string_view to_string(SessionEventKind kind) {
  static constexpr std::array<std::string_view, 6> kNames = {
      "state_changed", "force_clamped",      "speed_limited",
      "breakaway",     "telemetry_overflow", "workspace_wall"};
  return kNames[static_cast<std::size_t>(kind)];
}

}  // namespace bead::engine
