#include "engine/therapy/sample.hpp"

#include "engine/core/enum_names.hpp"

namespace bead::engine {
namespace {

constexpr EnumNames<SessionEventKind, 12> kEventKinds{
    {"state_changed", "force_clamped", "speed_limited", "breakaway", "telemetry_overflow",
     "workspace_wall", "stall", "storage_fault", "input_connected", "input_ended",
     "assistance_changed", "stiffness_changed"}};
constexpr EnumNames<TrialOutcome, 5> kOutcomes{
    {"reached", "timed_out", "caught", "missed", "aborted"}};

}  // namespace

std::string_view to_string(SessionEventKind kind) {
  return kEventKinds.name(kind);
}
std::string_view to_string(TrialOutcome outcome) {
  return kOutcomes.name(outcome);
}
std::optional<SessionEventKind> session_event_kind_from_string(std::string_view text) {
  return kEventKinds.value(text);
}

bool trial_outcome_from_string(std::string_view text, TrialOutcome& outcome) {
  const auto value = kOutcomes.value(text);
  if (value) outcome = *value;
  return value.has_value();
}

}  // namespace bead::engine
