#include "engine/therapy/assist_as_needed.hpp"

#include <algorithm>
#include <cmath>

#include "engine/core/enum_names.hpp"
#include "engine/therapy/sample.hpp"

namespace bead::engine {
namespace {

constexpr EnumNames<AssistanceChange, 4> kChanges{{"none", "lowered", "raised", "therapist"}};

// Steps of 0.1 give 0.7, not 0.7000000000000001: assistance is kept to a millionth.
double tidy(double assistance) {
  return std::round(assistance * 1e6) / 1e6;
}

}  // namespace

std::string_view to_string(AssistanceChange change) {
  return kChanges.name(change);
}

bool assistance_change_from_string(std::string_view text, AssistanceChange& change) {
  const auto value = kChanges.value(text);
  if (value) change = *value;
  return value.has_value();
}

TrialVerdict judge_trial(const AssistAsNeeded& rule, const TrialRecord& trial) {
  switch (trial.outcome) {
    case TrialOutcome::timed_out:
    case TrialOutcome::missed:
      return TrialVerdict::failure;
    case TrialOutcome::aborted:
      return TrialVerdict::neither;
    case TrialOutcome::reached:
    case TrialOutcome::caught:
      break;
  }
  if (trial.robot_initiated) return TrialVerdict::failure;
  const double moving_s = trial.end_s - trial.start_s - trial.initiation_s;
  const bool accurate = trial.endpoint_error_m <= rule.max_endpoint_error_m;
  const bool in_time = moving_s <= rule.max_time_ratio * trial.planned_duration_s;
  return accurate && in_time ? TrialVerdict::success : TrialVerdict::neither;
}

AssistanceState next_assistance(const AssistAsNeeded& rule, const AssistanceState& state,
                                const TrialRecord& trial) {
  AssistanceState next = state;
  next.change = AssistanceChange::none;
  switch (judge_trial(rule, trial)) {
    case TrialVerdict::success:
      if (++next.successes >= rule.successes_to_lower) {
        next.successes = 0;
        const double lowered = tidy(std::max(rule.min_assistance, state.assistance - rule.step));
        if (lowered < state.assistance) {
          next.assistance = lowered;
          next.change = AssistanceChange::lowered;
        }
      }
      break;
    case TrialVerdict::failure: {
      next.successes = 0;
      const double raised = tidy(std::min(rule.max_assistance, state.assistance + rule.step));
      if (raised > state.assistance) {
        next.assistance = raised;
        next.change = AssistanceChange::raised;
      }
      break;
    }
    case TrialVerdict::neither:
      next.successes = 0;
      break;
  }
  return next;
}

}  // namespace bead::engine
