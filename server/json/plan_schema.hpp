#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

#include "engine/sim/ball.hpp"
#include "engine/therapy/plan.hpp"

namespace bead::server {

// The one description of a session plan's JSON (docs/api.md "Plans"): every field with its type,
// unit, range, help and the exercises that take it. plan_json reads and writes plans by it, its
// unknown-field errors list it, and GET /api/schema/plan serves it as a JSON Schema, from which
// the dashboard builds its plan form. Defaults are the engine structs' own (engine::Plan,
// engine::Exercise, engine::SuperpositionPart): a field's default is its member's value in a
// default-constructed struct.

enum class PlanFieldType : std::uint8_t {
  choice,   // a string of `choices` (kind, mode)
  number,   // min..max
  integer,  // min..max
  boolean,
  point,       // [x, y, z] in metres (or m/s for a launch velocity)
  points,      // min..max points
  time_map,    // {"kind": ..., "b_per_s": ...} (docs/api.md "Trajectory specs")
  parts,       // min..max superposition parts (part_fields)
  launch,      // {"position", "velocity"} (launch_fields)
  adaptation,  // {"kind": "assist_as_needed", ...} (adaptation_fields)
  exercises    // min..max exercises (exercise_fields)
};

// Where a form shows a field of an exercise.
enum class PlanFieldGroup : std::uint8_t { exercise, where, timing, mode, guidance };

// A superposition's target (and an up-and-over's "to"): the exercise's first target.
struct FirstTarget {};
struct AllTargets {};

// Where a field's value lives in the engine's structs (none: read and written by hand).
using PlanFieldMember =
    std::variant<std::monostate, double engine::Exercise::*, int engine::Exercise::*,
                 bool engine::Exercise::*, Eigen::Vector3d engine::Exercise::*, FirstTarget,
                 AllTargets, double engine::Plan::*, int engine::Plan::*,
                 double engine::SuperpositionPart::*, Eigen::Vector3d engine::SuperpositionPart::*,
                 Eigen::Vector3d engine::BallConfig::*, double engine::AssistAsNeeded::*,
                 int engine::AssistAsNeeded::*>;

// Which exercises take a field; null: every one.
using TakesField = bool (*)(engine::ExerciseKind, engine::TherapyMode);

struct PlanField {
  std::string_view name;
  PlanFieldType type = PlanFieldType::number;
  PlanFieldGroup group = PlanFieldGroup::exercise;
  std::string_view label{};  // a form's label
  std::string_view unit{};   // "s", "N/m", … ("" for none)
  std::string_view help{};   // what it does, in a therapist's words
  PlanFieldMember member{};
  bool required = false;
  double min = 0.0;  // numbers: the range; lists: the number of entries
  double max = 0.0;
  double step = 0.0;  // a form's increment
  // Kinds that take the field (bits of engine::ExerciseKind; 0: every kind) and the modes, for
  // exercise fields.
  std::uint8_t kinds = 0;
  TakesField takes = nullptr;
  // Shown in a form's "Advanced" section: settings a therapist rarely changes.
  bool advanced = false;
  // Who takes it, for an unknown-field message ("for mode \"active\""); "" for no hint.
  std::string_view for_whom{};
  // Why the range's lower end is what it is, for a value at or below 0 (a number) or a list
  // shorter than min.
  std::string_view lower_limit_note{};
  // A first value for a new exercise's required field (JSON text).
  std::string_view example{};
  // The exercise's field whose value is this one's default (a part's duration_s), if any.
  std::string_view default_field{};
  // Read but written as another field: target switching is written as its one part.
  bool written = true;
  // A place the hand goes (not a displacement or a ball's launch): it may be given relative to
  // the patient's calibrated reach (server/json/plan_frame.hpp).
  bool position = false;
};

// The field's member as a `T` (e.g. double engine::Exercise::*), or null.
template <class T>
const T* member_as(const PlanField& field);

// Bit of `kind` in PlanField::kinds.
constexpr std::uint8_t kind_bit(engine::ExerciseKind kind) {
  return static_cast<std::uint8_t>(1u << static_cast<unsigned>(kind));
}

const std::vector<PlanField>& plan_fields();      // force_cap_n, ..., exercises (the last)
const std::vector<PlanField>& exercise_fields();  // in the order forms and messages list them
const std::vector<PlanField>& part_fields();      // a superposition part
const std::vector<PlanField>& launch_fields();    // an intercept's launch
// An exercise's adaptation rule, besides its "kind" (the one kind: kAdaptationKind).
const std::vector<PlanField>& adaptation_fields();
inline constexpr std::string_view kAdaptationKind = "assist_as_needed";

// Every exercise kind and therapy mode, with a label and help for a form.
inline constexpr engine::ExerciseKind kExerciseKinds[] = {
    engine::ExerciseKind::point_to_point, engine::ExerciseKind::up_and_over,
    engine::ExerciseKind::superposition, engine::ExerciseKind::fork,
    engine::ExerciseKind::intercept};
inline constexpr engine::TherapyMode kTherapyModes[] = {engine::TherapyMode::passive,
                                                        engine::TherapyMode::active_assisted,
                                                        engine::TherapyMode::active};
struct PlanChoice {
  std::string_view label;
  std::string_view help;
};
PlanChoice kind_choice(engine::ExerciseKind kind);
PlanChoice mode_choice(engine::TherapyMode mode);

// Whether an exercise of `kind` and `mode` takes the field.
bool takes_field(const PlanField& field, engine::ExerciseKind kind, engine::TherapyMode mode);

// The field's default (its member in a default-constructed struct), null when it has none.
nlohmann::json field_default(const PlanField& field, engine::TherapyMode mode);

// The whole description as a JSON Schema (draft 2020-12), with each field's label ("title"),
// help ("description"), unit ("x-unit"), form group ("x-group") and step ("x-step"); one
// variant per exercise kind and mode.
const nlohmann::ordered_json& plan_json_schema();

template <class T, class Variant>
struct is_plan_field_member;
template <class T, class... Ts>
struct is_plan_field_member<T, std::variant<Ts...>>
    : std::bool_constant<(std::is_same_v<T, Ts> || ...)> {};

template <class T>
const T* member_as(const PlanField& field) {
  if constexpr (is_plan_field_member<T, PlanFieldMember>::value)
    return std::get_if<T>(&field.member);
  else
    return nullptr;
}

}  // namespace bead::server
