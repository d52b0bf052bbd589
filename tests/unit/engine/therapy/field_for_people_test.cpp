#include "engine/therapy/field_for_people.hpp"

#include <gtest/gtest.h>

namespace bead::engine {
namespace {

TEST(FieldForPeople, NamesAPlanFieldInWordsCountingFromOne) {
  EXPECT_EQ(field_for_people("plan.exercises[0].targets[1]"), "Exercise 1, target 2");
  EXPECT_EQ(field_for_people("plan.exercises[2].start"), "Exercise 3, start");
  EXPECT_EQ(field_for_people("plan.exercises[0].new_target"), "Exercise 1, new target");
  EXPECT_EQ(field_for_people("plan.exercises[1].launch.position"), "Exercise 2, launch position");
  EXPECT_EQ(field_for_people("plan.exercises[0].parts[1].to"), "Exercise 1, part 2, to");
  EXPECT_EQ(field_for_people("spec.to"), "Spec to");
}

TEST(FieldForPeople, LeavesAPathItCannotReadAsItIs) {
  EXPECT_EQ(field_for_people("plan.exercises[x].start"), "plan.exercises[x].start");
  EXPECT_EQ(field_for_people("plan"), "plan");
  EXPECT_EQ(field_for_people(""), "");
}

}  // namespace
}  // namespace bead::engine
