#include "engine/therapy/sample.hpp"

#include <array>

namespace bead::engine {

std::string_view to_string(SessionEventKind kind) {
  static constexpr std::array<std::string_view, 7> kNames = {
      "state_changed",      "force_clamped",  "speed_limited", "breakaway",
      "telemetry_overflow", "workspace_wall", "stall"};
  return kNames[static_cast<std::size_t>(kind)];
}

namespace {
constexpr std::array<std::string_view, 5> kOutcomeNames = {"reached", "timed_out", "caught",
                                                           "missed", "aborted"};
}  // namespace

std::string_view to_string(TrialOutcome outcome) {
  return kOutcomeNames[static_cast<std::size_t>(outcome)];
}

bool trial_outcome_from_string(std::string_view text, TrialOutcome& outcome) {
  for (std::size_t i = 0; i < kOutcomeNames.size(); ++i) {
    if (kOutcomeNames[i] == text) {
      outcome = static_cast<TrialOutcome>(i);
      return true;
    }
  }
  return false;
}

}  // namespace bead::engine
