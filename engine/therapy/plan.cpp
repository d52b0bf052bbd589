#include "engine/therapy/plan.hpp"

#include "engine/core/enum_names.hpp"

namespace bead::engine {
namespace {

constexpr EnumNames<ExerciseKind, 5> kKinds{
    {"point_to_point", "up_and_over", "superposition", "fork", "intercept"}};
constexpr EnumNames<TherapyMode, 3> kModes{{"passive", "active_assisted", "active"}};

template <typename Enum, std::size_t N>
bool from_name(const EnumNames<Enum, N>& names, std::string_view text, Enum& out) {
  const auto value = names.value(text);
  if (value) out = *value;
  return value.has_value();
}

}  // namespace

std::string_view to_string(ExerciseKind kind) {
  return kKinds.name(kind);
}
std::string_view to_string(TherapyMode mode) {
  return kModes.name(mode);
}
bool exercise_kind_from_string(std::string_view text, ExerciseKind& kind) {
  return from_name(kKinds, text, kind);
}
bool therapy_mode_from_string(std::string_view text, TherapyMode& mode) {
  return from_name(kModes, text, mode);
}

}  // namespace bead::engine
