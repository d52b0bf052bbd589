#pragma once

#include <cstdint>
#include <vector>

#include "engine/device/robot_config.hpp"
#include "engine/therapy/plan.hpp"
#include "engine/trajectory/trajectory.hpp"

namespace bead::engine {

// One planned movement: a trial. The times are nominal (the plan run without waiting for the
// patient): active modes wait for initiation and follow the patient, so the live times differ.
struct Movement : MovementSettings {
  std::int32_t index = 0;
  std::int32_t exercise_index = 0;
  std::int32_t repetition = 0;
  bool is_return = false;
  // The robot's move to an exercise's start between exercises, with the default guidance.
  bool is_transfer = false;
  ExerciseKind kind = ExerciseKind::point_to_point;
  TherapyMode mode = TherapyMode::passive;
  double start_s = 0.0;  // nominal: the bead starts moving
  double end_s = 0.0;    // nominal: the movement ends (settling not counted)
  // The planned path from the movement's planned start (a fork: to its first target).
  Trajectory path;
  // A fork's offered targets and the planned path to each (empty for every other kind).
  std::vector<Eigen::Vector3d> offered;
  std::vector<Trajectory> offered_paths;
  // The movement starts where the previous one ended, which only the session knows (after a
  // fork or a catch). Every movement starts where the bead is: the session blends any offset
  // from the planned start out over the movement.
  bool starts_where_previous_ended = false;
  // A shaped path (over an obstacle, to a shelf) keeps its shape in every mode, and the patient
  // follows it; other paths are straight reaches, replanned from the hand when assisted.
  bool keeps_shape = false;
  // An intercept: the ball, launched when the movement starts, is in play for window_s; the
  // robot's plan meets it at intercept_s after the launch, at path.end().
  bool has_ball = false;
  BallConfig ball;
  double ball_window_s = 0.0;
  double intercept_s = 0.0;

  std::size_t option_count() const { return offered.empty() ? 1 : offered.size(); }
  const Eigen::Vector3d& option(std::size_t i) const {
    return offered.empty() ? path.end() : offered[i];
  }
  const Trajectory& option_path(std::size_t i) const {
    return offered_paths.empty() ? path : offered_paths[i];
  }
};

// A plan expanded into its movements, in order. Each repetition of an exercise runs
// start -> target_1 [-> start] -> target_2 [-> start] ...; each movement is preceded by the
// exercise's rest and followed by a settling time (kSettleS at most) in which the hand comes to
// its target.
struct MovementSchedule {
  static constexpr double kSettleS = 0.5;

  std::vector<Movement> movements;
  double duration_s = 0.0;                         // nominal
  Eigen::Vector3d home = Eigen::Vector3d::Zero();  // where the hand starts
  // The plan's trials before its start_at_trial are left out: movements[0] is the plan's trial
  // first_trial, and the whole plan has plan_trials. A start_at_trial past the plan's last trial
  // leaves none out (check_plan refuses it).
  std::int32_t first_trial = 0;
  std::int32_t plan_trials = 0;

  // Stops expanding once it has more than max_movements (for a caller that refuses such plans).
  static MovementSchedule from_plan(const Plan& plan, const RobotConfig& robot = {},
                                    std::size_t max_movements = SIZE_MAX);
  // How many times from_plan has run in this process: tests count the expansions a request
  // costs.
  static std::uint64_t expansions();

 private:
  void start_at(std::int32_t trial);
};

}  // namespace bead::engine
