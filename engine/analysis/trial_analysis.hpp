#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "engine/analysis/movement_metrics.hpp"
#include "engine/therapy/movement_schedule.hpp"
#include "engine/therapy/sample.hpp"

namespace bead::engine {

// A caught ball (Fligge's interception point, IP): when and where the hand caught it, and for a
// movement with a distinct PMV how long before and how far from the catch that was.
struct Interception {
  double time_s = 0.0;  // session time
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<double> pmv_to_ip_s;
  std::optional<double> pmv_to_ip_m;
};

// A trial's metrics: its movement's (docs/architecture.md "Analysis"; an Error when it did not
// move), the work the robot and the patient did on the end effector, and for a fork the choice.
struct TrialMetrics {
  Result<MovementMetrics> movement = Error{engine::ErrorCode::no_movement, "not analysed", ""};
  double robot_work_j = 0.0;    // integral of commanded force . hand velocity
  double patient_work_j = 0.0;  // integral of measured interaction force . hand velocity
  // The robot's share of the positive work done on the end effector (0 with no work at all).
  double assistance_ratio = 0.0;
  std::optional<bool> choice_correct;        // forks: the selected target is the intended one
  std::optional<double> decision_time_s;     // forks: cue to the selection
  std::optional<Interception> interception;  // intercepts that caught the ball
};

// Collects a session's telemetry trial by trial, off the control tick (the telemetry pump,
// bead simulate), and analyses a trial when its record arrives.
class TrialAnalyzer {
 public:
  static constexpr std::size_t kMaxSamples = 600'000;  // 10 min at 1 kHz; later ones are left out

  explicit TrialAnalyzer(const MovementSchedule& schedule) : schedule_(schedule) {}
  void add(const Sample& sample);
  // The metrics of `trial`, from the samples added with its index; forgets them and any before.
  TrialMetrics analyze(const TrialRecord& trial);

 private:
  const MovementSchedule& schedule_;
  std::vector<Sample> samples_;  // of the trials not analysed yet, in order
};

}  // namespace bead::engine
