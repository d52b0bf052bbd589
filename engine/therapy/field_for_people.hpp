#pragma once

#include <string>

namespace bead::engine {

// A field path of a plan as a therapist would name it in a sentence:
// "plan.exercises[0].targets[1]" -> "Exercise 1, target 2"; "plan.exercises[2].start" ->
// "Exercise 3, start"; "plan.exercises[0].launch.position" -> "Exercise 1, launch position".
// Lists count from 1; "plan" is left out. The path itself stays in an error's `field`.
std::string field_for_people(const std::string& path);

}  // namespace bead::engine
