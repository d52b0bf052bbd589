#include "server/json/plan_schema.hpp"

#include <string>

#include "engine/device/robot_config.hpp"
#include "engine/therapy/plan_check.hpp"
#include "server/json/json_reader.hpp"
#include "server/json/trajectory_json.hpp"

namespace bead::server {
namespace {

using engine::Exercise;
using engine::ExerciseKind;
using engine::TherapyMode;
using nlohmann::json;

constexpr std::uint8_t kPointToPoint = kind_bit(ExerciseKind::point_to_point);
constexpr std::uint8_t kUpAndOver = kind_bit(ExerciseKind::up_and_over);
constexpr std::uint8_t kSuperposition = kind_bit(ExerciseKind::superposition);
constexpr std::uint8_t kFork = kind_bit(ExerciseKind::fork);
constexpr std::uint8_t kIntercept = kind_bit(ExerciseKind::intercept);

}  // namespace

PlanChoice kind_choice(ExerciseKind kind) {
  switch (kind) {
    case ExerciseKind::point_to_point:
      return {"Point to point", "Smooth reaches to the targets, one after another."};
    case ExerciseKind::up_and_over:
      return {"Up and over", "A reach over an obstacle: the hand is lifted on the way."};
    case ExerciseKind::superposition:
      return {"Superposition",
              "A reach to a target with later movements added on top, e.g. a reach to a shelf "
              "or a target that jumps during the reach."};
    case ExerciseKind::fork:
      return {"Fork (target choice)",
              "Several targets are offered; the patient chooses one by pushing toward it."};
    case ExerciseKind::intercept:
      return {"Intercept (catch a ball)",
              "A ball is thrown; the hand is taken to meet it where it comes into reach."};
  }
  return {};
}

PlanChoice mode_choice(TherapyMode mode) {
  switch (mode) {
    case TherapyMode::passive:
      return {"Passive", "The robot moves the arm; the patient need not help."};
    case TherapyMode::active_assisted:
      return {"Active-assisted",
              "The patient starts each movement with a push; the robot then helps along."};
    case TherapyMode::active:
      return {"Active",
              "The patient moves; the robot only steps in when the hand strays from the path."};
  }
  return {};
}

namespace {

bool initiation_timeout_taken(ExerciseKind, TherapyMode mode) {
  return mode == TherapyMode::active_assisted;
}
bool active_taken(ExerciseKind, TherapyMode mode) {
  return mode == TherapyMode::active;
}
bool adaptation_taken(ExerciseKind, TherapyMode mode) {
  return mode != TherapyMode::passive;
}
// An intercept's time is the ball's flight (duration_s), so it has no movement timeout.
bool movement_timeout_taken(ExerciseKind kind, TherapyMode mode) {
  return mode == TherapyMode::active && kind != ExerciseKind::intercept;
}

const std::vector<PlanField> kPlanFields = {
    {.name = "force_cap_n",
     .type = PlanFieldType::number,
     .label = "Session force cap",
     .unit = "N",
     .help = "The most force the robot may use on the arm in this session; it limits every "
             "exercise's own force cap.",
     .member = &engine::Plan::force_cap_n,
     .min = 1.0,
     .max = engine::kMaxTherapyForceCapN,  // the most therapy asks of the device
     .step = 1.0},
    {.name = "start_at_trial",
     .type = PlanFieldType::integer,
     .label = "Start at trial",
     .help = "Begin the session at this trial of the plan (0: the first), leaving out the ones "
             "before; \"Continue plan\" sets it to where a stopped session ended.",
     .member = &engine::Plan::start_at_trial,
     .min = 0.0,
     .max = static_cast<double>(engine::kMaxPlanMovements - 1),
     .step = 1.0,
     .advanced = true},
    {.name = "arm",
     .type = PlanFieldType::choice,
     .label = "Made for the",
     .help = "The arm the plan was made for (left or right): for a patient whose other arm is "
             "affected it runs mirrored, left and right swapped. Not given: it runs as written.",
     .advanced = true},
    {.name = "exercises",
     .type = PlanFieldType::exercises,
     .label = "Exercises",
     .help = "The exercises of the session, run in this order.",
     .required = true,
     .min = 1.0,
     .max = 20.0},
};

const std::vector<PlanField> kExerciseFields = {
    {.name = "kind",
     .type = PlanFieldType::choice,
     .label = "Exercise",
     .help = "What the arm does.",
     .required = true},
    {.name = "mode",
     .type = PlanFieldType::choice,
     .label = "Mode",
     .help = "How much the patient does and how much the robot does.",
     .example = "\"passive\""},
    // Where
    {.name = "start",
     .type = PlanFieldType::point,
     .group = PlanFieldGroup::where,
     .label = "Start",
     .unit = "m",
     .help = "Where each movement starts, from the centre of the workspace (x toward "
             "the robot, y to the patient's right, z up); a later repetition first moves back "
             "here.",
     .member = &Exercise::start,
     .kinds = kPointToPoint | kSuperposition | kFork | kIntercept,
     .position = true},
    {.name = "from",
     .type = PlanFieldType::point,
     .group = PlanFieldGroup::where,
     .label = "From",
     .unit = "m",
     .help = "Where the reach over the obstacle starts; the return crosses the obstacle again.",
     .member = &Exercise::start,
     .kinds = kUpAndOver,
     .position = true},
    {.name = "to",
     .type = PlanFieldType::point,
     .group = PlanFieldGroup::where,
     .label = "To",
     .unit = "m",
     .help = "Where the reach over the obstacle ends.",
     .member = FirstTarget{},
     .required = true,
     .kinds = kUpAndOver,
     .example = "[0.12, 0, 0]",
     .position = true},
    {.name = "height_m",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::where,
     .label = "Lift height",
     .unit = "m",
     .help = "How high the hand is lifted over the obstacle, halfway along the reach.",
     .member = &Exercise::height_m,
     .required = true,
     .min = 0.01,
     .max = 0.3,
     .step = 0.01,
     .kinds = kUpAndOver,
     .example = "0.06"},
    {.name = "target",
     .type = PlanFieldType::point,
     .group = PlanFieldGroup::where,
     .label = "Target",
     .unit = "m",
     .help = "Where the first reach goes; the later movements start from there.",
     .member = FirstTarget{},
     .required = true,
     .kinds = kSuperposition,
     .example = "[0.12, 0, 0]",
     .position = true},
    {.name = "parts",
     .type = PlanFieldType::parts,
     .group = PlanFieldGroup::where,
     .label = "Later movements",
     .help = "Movements added on top of the reach, each starting a while after it (e.g. a lift "
             "to a shelf). Give these or a target switch, not both.",
     .min = 1.0,
     .max = 8.0,
     .kinds = kSuperposition,
     .example = R"([{"displacement": [0, 0, 0.08], "start_s": 1}])"},
    {.name = "switch_at_s",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::where,
     .label = "Target switches after",
     .unit = "s",
     .help = "Target switch: this long into the reach the target jumps to the new target "
             "(before the reach's duration ends). Give this with the new target instead of "
             "later movements.",
     .min = 0.0,
     .max = 30.0,
     .step = 0.1,
     .kinds = kSuperposition,
     .written = false},
    {.name = "new_target",
     .type = PlanFieldType::point,
     .group = PlanFieldGroup::where,
     .label = "New target",
     .unit = "m",
     .help = "Target switch: where the target jumps to.",
     .kinds = kSuperposition,
     .written = false,
     .position = true},
    {.name = "targets",
     .type = PlanFieldType::points,
     .group = PlanFieldGroup::where,
     .label = "Targets",
     .unit = "m",
     .help = "The targets, reached in this order.",
     .member = AllTargets{},
     .required = true,
     .min = 1.0,
     .max = 50.0,
     .kinds = kPointToPoint,
     .example = "[[0.12, 0, 0]]",
     .position = true},
    {.name = "targets",
     .type = PlanFieldType::points,
     .group = PlanFieldGroup::where,
     .label = "Offered targets",
     .unit = "m",
     .help = "The targets offered at once; the patient chooses one by the direction of their "
             "push. They must lie apart (at least 20° as seen from the start).",
     .member = AllTargets{},
     .required = true,
     .min = 2.0,
     .max = 8.0,
     .kinds = kFork,
     .lower_limit_note = "a fork offers at least two targets",
     .example = "[[0.12, -0.08, 0], [0.12, 0.08, 0]]",
     .position = true},
    {.name = "launch",
     .type = PlanFieldType::launch,
     .group = PlanFieldGroup::where,
     .label = "Ball launch",
     .help = "Where the ball is thrown from and how fast; it flies under gravity.",
     .required = true,
     .kinds = kIntercept,
     .example = R"({"position": [-1, 0, 0.1], "velocity": [2, 0, 2.5]})"},
    // Timing
    {.name = "duration_s",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::timing,
     .label = "Movement duration",
     .unit = "s",
     .help = "How long each movement takes; for a ball, how long it is in play.",
     .member = &Exercise::duration_s,
     .min = 0.2,
     .max = 30.0,
     .step = 0.1},
    {.name = "repetitions",
     .type = PlanFieldType::integer,
     .group = PlanFieldGroup::timing,
     .label = "Repetitions",
     .help = "How many times the exercise is run.",
     .member = &Exercise::repetitions,
     .min = 1.0,
     .max = 100.0,
     .step = 1.0},
    {.name = "rest_s",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::timing,
     .label = "Rest before each movement",
     .unit = "s",
     .help = "A pause before every movement, with the hand held still.",
     .member = &engine::MovementSettings::rest_s,
     .min = 0.0,
     .max = 60.0,
     .step = 0.1},
    {.name = "return_to_start",
     .type = PlanFieldType::boolean,
     .group = PlanFieldGroup::timing,
     .label = "Return to the start after each target",
     .help = "After each target (a fork's choice, a catch) the hand moves back to the start.",
     .member = &Exercise::return_to_start},
    {.name = "time_map",
     .type = PlanFieldType::time_map,
     .group = PlanFieldGroup::timing,
     .label = "Time map",
     .help = "How each movement runs in time: evenly (linear), speeding up or slowing down "
             "(quadratic, passive only), or at the patient's own pace (progress, active only).",
     .advanced = true},
    // Mode
    {.name = "force_threshold_n",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::mode,
     .label = "Initiation force",
     .unit = "N",
     .help = "How hard the patient must push toward a target to start the movement (or choose "
             "a fork's target); below every force cap.",
     .member = &engine::MovementSettings::force_threshold_n,
     .min = 0.5,
     .max = 50.0,
     .step = 0.5,
     .takes = engine::waits_for_initiation,
     .for_whom = "mode \"active_assisted\" and forks in \"active\""},
    {.name = "initiation_timeout_s",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::mode,
     .label = "Robot starts after",
     .unit = "s",
     .help = "If the patient has not started the movement by then, the robot starts it.",
     .member = &engine::MovementSettings::initiation_timeout_s,
     .min = 0.5,
     .max = 120.0,
     .step = 0.5,
     .takes = initiation_timeout_taken,
     .for_whom = "mode \"active_assisted\""},
    {.name = "corridor_m",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::mode,
     .label = "Corridor",
     .unit = "m",
     .help = "How far the hand may stray from the path before the robot pushes it back.",
     .member = &engine::MovementSettings::corridor_m,
     .min = 0.001,
     .max = 0.2,
     .step = 0.005,
     .takes = active_taken,
     .for_whom = "mode \"active\"",
     .lower_limit_note = "the corridor is the room around the path in which the robot leaves "
                         "the hand free; use 0.001 to 0.2 m"},
    {.name = "stall_s",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::mode,
     .label = "Stall after",
     .unit = "s",
     .help = "No progress along the path for this long is recorded as a stall.",
     .member = &engine::MovementSettings::stall_s,
     .min = 0.5,
     .max = 60.0,
     .step = 0.5,
     .takes = active_taken,
     .for_whom = "mode \"active\""},
    {.name = "movement_timeout_s",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::mode,
     .label = "Movement time-out",
     .unit = "s",
     .help = "A movement not finished by then is given up (timed out).",
     .member = &engine::MovementSettings::movement_timeout_s,
     .min = 1.0,
     .max = 3600.0,
     .step = 1.0,
     .takes = movement_timeout_taken,
     .for_whom = "mode \"active\", not for an intercept, which lasts the ball's flight "
                 "(duration_s)"},
    // Guidance
    {.name = "stiffness_n_per_m",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::guidance,
     .label = "Bead stiffness",
     .unit = "N/m",
     .help = "How firmly the robot draws the hand to the moving guide point: higher is firmer.",
     .member = &engine::MovementSettings::stiffness_n_per_m,
     .min = 0.0,
     .max = 5000.0,
     .step = 50.0,
     .advanced = true},
    {.name = "damping_ns_per_m",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::guidance,
     .label = "Bead damping",
     .unit = "N·s/m",
     .help = "How much the robot calms the hand's motion around the guide point.",
     .member = &engine::MovementSettings::damping_ns_per_m,
     .min = 0.0,
     .max = 500.0,
     .step = 5.0,
     .advanced = true},
    {.name = "assistance",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::guidance,
     .label = "Assistance",
     .unit = "0–1",
     .help = "Scales the robot's help: 1 is full help, 0 none.",
     .member = &engine::MovementSettings::assistance,
     .min = 0.0,
     .max = 1.0,
     .step = 0.05},
    {.name = "adaptation",
     .type = PlanFieldType::adaptation,
     .group = PlanFieldGroup::guidance,
     .label = "Assist as needed",
     .help = "Adapts the assistance between reaches: a step less after a run of good reaches, a "
             "step more after a failed one, within the bounds given.",
     .takes = adaptation_taken,
     .advanced = true,
     .for_whom = "modes \"active_assisted\" and \"active\" (a passive exercise is moved by the "
                 "robot)",
     .example = R"({"kind": "assist_as_needed", "step": 0.1, "min_assistance": 0.2})"},
    {.name = "force_cap_n",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::guidance,
     .label = "Force cap",
     .unit = "N",
     .help = "The most force the robot may use on the arm in this exercise.",
     .member = &engine::MovementSettings::force_cap_n,
     .min = 1.0,
     .max = engine::kMaxTherapyForceCapN,  // the most therapy asks of the device
     .step = 1.0},
    {.name = "target_radius_m",
     .type = PlanFieldType::number,
     .group = PlanFieldGroup::guidance,
     .label = "Target radius",
     .unit = "m",
     .help = "How close to a target counts as reaching it.",
     .member = &engine::MovementSettings::target_radius_m,
     .min = 0.005,
     .max = 0.1,
     .step = 0.005,
     .advanced = true},
};

const std::vector<PlanField> kPartFields = {
    {.name = "displacement",
     .type = PlanFieldType::point,
     .label = "Displacement",
     .unit = "m",
     .help = "Where this movement takes the hand, relative to where the previous one ends.",
     .member = &engine::SuperpositionPart::displacement,
     .required = true,
     .example = "[0, 0, 0.08]"},
    {.name = "start_s",
     .type = PlanFieldType::number,
     .label = "Starts after",
     .unit = "s",
     .help = "How long after the reach starts this movement begins.",
     .member = &engine::SuperpositionPart::start_s,
     .required = true,
     .min = 0.0,
     .max = 60.0,
     .step = 0.1,
     .example = "1"},
    {.name = "duration_s",
     .type = PlanFieldType::number,
     .label = "Duration",
     .unit = "s",
     .help = "How long this movement takes (the exercise's movement duration unless given).",
     .member = &engine::SuperpositionPart::duration_s,
     .min = 0.2,
     .max = 30.0,
     .step = 0.1,
     .default_field = "duration_s"},
};

const std::vector<PlanField> kAdaptationFields = {
    {.name = "step",
     .type = PlanFieldType::number,
     .label = "Step",
     .unit = "0–1",
     .help = "How much the assistance changes at a time.",
     .member = &engine::AssistAsNeeded::step,
     .min = 0.01,
     .max = 0.5,
     .step = 0.05},
    {.name = "min_assistance",
     .type = PlanFieldType::number,
     .label = "Least assistance",
     .unit = "0–1",
     .help = "The assistance never falls below this.",
     .member = &engine::AssistAsNeeded::min_assistance,
     .min = 0.0,
     .max = 1.0,
     .step = 0.05},
    {.name = "max_assistance",
     .type = PlanFieldType::number,
     .label = "Most assistance",
     .unit = "0–1",
     .help = "The assistance never rises above this.",
     .member = &engine::AssistAsNeeded::max_assistance,
     .min = 0.0,
     .max = 1.0,
     .step = 0.05},
    {.name = "successes_to_lower",
     .type = PlanFieldType::integer,
     .label = "Good reaches before less help",
     .help = "How many good reaches in a row lower the assistance by a step.",
     .member = &engine::AssistAsNeeded::successes_to_lower,
     .min = 1,
     .max = 20,
     .step = 1},
    {.name = "max_endpoint_error_m",
     .type = PlanFieldType::number,
     .label = "Good reach: accuracy",
     .unit = "m",
     .help = "A good reach ends at most this far from its target.",
     .member = &engine::AssistAsNeeded::max_endpoint_error_m,
     .min = 0.001,
     .max = 0.2,
     .step = 0.005},
    {.name = "max_time_ratio",
     .type = PlanFieldType::number,
     .label = "Good reach: time",
     .unit = "× planned",
     .help = "A good reach moves within this multiple of its planned duration.",
     .member = &engine::AssistAsNeeded::max_time_ratio,
     .min = 1.0,
     .max = 10.0,
     .step = 0.1},
};

const std::vector<PlanField> kLaunchFields = {
    {.name = "position",
     .type = PlanFieldType::point,
     .label = "Position",
     .unit = "m",
     .help = "Where the ball is thrown from (within 5 m of the workspace centre).",
     .member = &engine::BallConfig::position,
     .required = true},
    {.name = "velocity",
     .type = PlanFieldType::point,
     .label = "Velocity",
     .unit = "m/s",
     .help = "How fast and which way the ball is thrown (at most 10 m/s).",
     .member = &engine::BallConfig::velocity,
     .required = true},
};

// The field's member in a default-constructed Owner, null for a field of another struct.
template <class Owner>
json member_default(const PlanField& field) {
  const Owner owner{};
  if (auto m = member_as<double Owner::*>(field)) return owner.*(*m);
  if (auto m = member_as<int Owner::*>(field)) return owner.*(*m);
  if (auto m = member_as<bool Owner::*>(field)) return owner.*(*m);
  if (auto m = member_as<Eigen::Vector3d Owner::*>(field)) return point_to_json(owner.*(*m));
  return nullptr;
}

}  // namespace

const std::vector<PlanField>& plan_fields() {
  return kPlanFields;
}
const std::vector<PlanField>& exercise_fields() {
  return kExerciseFields;
}
const std::vector<PlanField>& part_fields() {
  return kPartFields;
}
const std::vector<PlanField>& launch_fields() {
  return kLaunchFields;
}
const std::vector<PlanField>& adaptation_fields() {
  return kAdaptationFields;
}

bool takes_field(const PlanField& field, ExerciseKind kind, TherapyMode mode) {
  if (field.kinds != 0 && (field.kinds & kind_bit(kind)) == 0) return false;
  return field.takes == nullptr || field.takes(kind, mode);
}

nlohmann::json field_default(const PlanField& field, TherapyMode mode) {
  if (field.required || !field.default_field.empty()) return nullptr;
  if (field.type == PlanFieldType::time_map)
    return time_map_to_json(engine::default_time_map(mode));
  if (field.name == "mode") return std::string(engine::to_string(Exercise{}.mode));
  for (const json& d :
       {member_default<Exercise>(field), member_default<engine::Plan>(field),
        member_default<engine::SuperpositionPart>(field), member_default<engine::BallConfig>(field),
        member_default<engine::AssistAsNeeded>(field)}) {
    if (!d.is_null()) return d;
  }
  return nullptr;
}

}  // namespace bead::server
