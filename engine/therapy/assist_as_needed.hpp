// Assist-as-needed between trials (docs/therapy.md "Assist-as-needed"): an exercise's assistance
// falls by a step after a run of good reaches and rises by a step after a failed one, within
// [min_assistance, max_assistance]. A staircase after the performance-based progressive therapy
// of Krebs et al. (2003), which adapts the robot's help to the patient's last block of trials.
// Deterministic: the next assistance depends on the rule, the state and the trial only.
#pragma once

#include <cstdint>
#include <string_view>

namespace bead::engine {

struct TrialRecord;

// Why a trial's assistance differs from the one before it.
enum class AssistanceChange : std::uint8_t {
  none,
  lowered,    // the reaches before it met the rule's criterion successes_to_lower times in a row
  raised,     // the reach before it failed: timed out, missed, or started by the robot
  therapist,  // the therapist changed it during the session
};
std::string_view to_string(AssistanceChange change);
bool assistance_change_from_string(std::string_view text, AssistanceChange& change);

// An exercise's adaptation rule (plan field `adaptation`); `enabled` false: none, the exercise
// runs at its own assistance throughout.
struct AssistAsNeeded {
  bool enabled = false;
  double step = 0.1;
  double min_assistance = 0.2;
  double max_assistance = 1.0;
  int successes_to_lower = 3;
  // A success: reached (or caught) by the patient's own start, at most this far from the
  // target at its end, and moved within this multiple of the planned duration.
  double max_endpoint_error_m = 0.02;
  double max_time_ratio = 1.5;
};

// What the rule keeps of an exercise between its trials.
struct AssistanceState {
  double assistance = 1.0;                           // for its next reach
  int successes = 0;                                 // in a row, since the last change
  AssistanceChange change = AssistanceChange::none;  // of `assistance`, not yet run
};

// Whether the trial counts as a success, a failure, or neither (the rule's criterion).
enum class TrialVerdict : std::uint8_t { success, failure, neither };
TrialVerdict judge_trial(const AssistAsNeeded& rule, const TrialRecord& trial);

// The state after a reach of the exercise (returns to the start are not judged).
AssistanceState next_assistance(const AssistAsNeeded& rule, const AssistanceState& state,
                                const TrialRecord& trial);

}  // namespace bead::engine
