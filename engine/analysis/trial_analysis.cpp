#include "engine/analysis/trial_analysis.hpp"

#include <algorithm>
#include <cmath>
#include <string>

namespace bead::engine {

void TrialAnalyzer::add(const Sample& sample) {
  // Paused samples stay: the session ticks on while paused, and a hold is a real stop.
  if (sample.trial_index < 0 ||
      (sample.state != SessionState::running && sample.state != SessionState::paused))
    return;
  if (samples_.size() < kMaxSamples) samples_.push_back(sample);
}

TrialMetrics TrialAnalyzer::analyze(const TrialRecord& trial) {
  TrialMetrics out;
  // Samples of later trials may already be here (a fast session runs ahead of its records);
  // those of this trial are the run with its index, and everything before it is done with.
  const auto first = std::find_if(samples_.begin(), samples_.end(),
                                  [&](const Sample& s) { return s.trial_index == trial.index; });
  const auto last = std::find_if(first, samples_.end(),
                                 [&](const Sample& s) { return s.trial_index != trial.index; });
  const std::vector<Sample> mine(first, last);
  if (first == samples_.end()) {
    // None of its samples: keep those of later trials.
    std::erase_if(samples_, [&](const Sample& s) { return s.trial_index < trial.index; });
  } else {
    samples_.erase(samples_.begin(), last);
  }
  if (mine.size() < 2) {
    out.movement =
        Error{engine::ErrorCode::no_samples, "no movement found: no samples of the trial", ""};
    return out;
  }
  SampledPath path;
  path.t0_s = mine.front().t_s;
  path.dt_s = mine[1].t_s - mine[0].t_s;
  for (std::size_t k = 1; k < mine.size(); ++k) {
    if (std::abs(mine[k].t_s - mine[k - 1].t_s - path.dt_s) > 0.5 * path.dt_s) {
      out.movement = Error{engine::ErrorCode::telemetry_gap,
                           "no analysis: the telemetry of the trial has a gap at t = " +
                               std::to_string(mine[k - 1].t_s) + " s (samples were lost)",
                           ""};
      return out;
    }
  }
  path.positions.reserve(mine.size());
  double robot_positive = 0.0, patient_positive = 0.0;
  for (const Sample& s : mine) {
    path.positions.push_back(s.hand_position);
    const double robot = s.command_force.dot(s.hand_velocity) * path.dt_s;
    const double patient = s.interaction_force.dot(s.hand_velocity) * path.dt_s;
    out.robot_work_j += robot;
    out.patient_work_j += patient;
    robot_positive += std::max(0.0, robot);
    patient_positive += std::max(0.0, patient);
  }
  if (robot_positive + patient_positive > 0.0)
    out.assistance_ratio = robot_positive / (robot_positive + patient_positive);

  MovementContext context;
  context.cue_s = trial.start_s;
  context.target = trial.target;
  const auto index = static_cast<std::size_t>(trial.index);
  if (index < schedule_.movements.size()) {
    const Movement& m = schedule_.movements[index];
    const std::size_t option =
        trial.selected_target >= 0
            ? std::min<std::size_t>(static_cast<std::size_t>(trial.selected_target),
                                    m.option_count() - 1)
            : 0;
    // A movement planned from where the last one ended has no fixed plan to deviate from.
    if (!m.starts_where_previous_ended) context.planned = &m.option_path(option);
    // A robot-initiated fork made no choice of the patient's.
    if (m.option_count() > 1 && !trial.robot_initiated) {
      if (trial.intended_target >= 0 && trial.selected_target >= 0)
        out.choice_correct = trial.selected_target == trial.intended_target;
      if (trial.selected_target >= 0) out.decision_time_s = trial.initiation_s;
    }
  }
  out.movement = analyze_movement(path, context);
  // The trial of a caught ball ends at the catch: its last sample is the interception point.
  if (trial.kind == ExerciseKind::intercept && trial.outcome == TrialOutcome::caught) {
    Interception ip;
    ip.time_s = mine.back().t_s;
    ip.position = mine.back().hand_position;
    if (out.movement && out.movement->pmv.distinct && out.movement->pmv.time_s <= ip.time_s) {
      ip.pmv_to_ip_s = ip.time_s - out.movement->pmv.time_s;
      ip.pmv_to_ip_m = (ip.position - out.movement->pmv.position).norm();
    }
    out.interception = ip;
  }
  return out;
}

}  // namespace bead::engine
