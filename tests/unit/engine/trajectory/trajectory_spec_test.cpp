#include "engine/trajectory/trajectory_spec.hpp"

#include <gtest/gtest.h>

#include <string>
#include <utility>

namespace bead::engine {
namespace {

const std::pair<TrajectoryKind, const char*> kKinds[] = {
    {TrajectoryKind::min_jerk, "min_jerk"},
    {TrajectoryKind::quintic, "quintic"},
    {TrajectoryKind::tau7, "tau7"},
    {TrajectoryKind::up_and_over, "up_and_over"},
    {TrajectoryKind::superposition, "superposition"},
};

TEST(TrajectorySpec, KindNames) {
  for (const auto& [kind, name] : kKinds) EXPECT_STREQ(to_string(kind), name);
}

TEST(TrajectorySpec, KindNamesReadBack) {
  for (const auto& [kind, name] : kKinds) {
    TrajectoryKind read =
        kind == TrajectoryKind::min_jerk ? TrajectoryKind::tau7 : TrajectoryKind::min_jerk;
    EXPECT_TRUE(trajectory_kind_from_string(name, read)) << name;
    EXPECT_EQ(read, kind) << name;
    EXPECT_TRUE(trajectory_kind_from_string(to_string(kind), read));
    EXPECT_EQ(read, kind);
  }
}

TEST(TrajectorySpec, UnknownKindNamesAreRejectedAndLeaveTheKind) {
  for (const char* text : {"", "minjerk", "MIN_JERK", "min_jerk ", "quintic5", "tau", "linear"}) {
    TrajectoryKind kind = TrajectoryKind::up_and_over;
    EXPECT_FALSE(trajectory_kind_from_string(text, kind)) << '"' << text << '"';
    EXPECT_EQ(kind, TrajectoryKind::up_and_over);
  }
}

TEST(TrajectorySpec, Defaults) {
  const TrajectorySpec spec;
  EXPECT_EQ(spec.kind, TrajectoryKind::min_jerk);
  EXPECT_EQ(spec.duration_s, 1.0);
  EXPECT_EQ(spec.mid_velocity_ratio, 15.0 / 16.0);
  EXPECT_EQ(spec.height_m, 0.0);
  EXPECT_EQ(spec.time_map.kind, TimeMapKind::linear);
  EXPECT_EQ(spec.start_s, 0.0);
  EXPECT_TRUE(spec.components.empty());
  EXPECT_TRUE(spec.from.at_rest());
  EXPECT_TRUE(spec.to.at_rest());
}

TEST(TrajectorySpec, BoundaryStateAtRestNeedsBothRatesZero) {
  BoundaryState s;
  s.p = Eigen::Vector3d(1.0, 2.0, 3.0);
  EXPECT_TRUE(s.at_rest());
  s.v.x() = 1e-300;
  EXPECT_FALSE(s.at_rest());
  s.v.setZero();
  s.a.z() = -1e-300;
  EXPECT_FALSE(s.at_rest());
}

}  // namespace
}  // namespace bead::engine
