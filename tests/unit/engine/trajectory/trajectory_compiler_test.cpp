#include "engine/trajectory/trajectory_compiler.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "spec_builders.hpp"

namespace bead::engine {
namespace {

using Shape = TrajectorySegment::Shape;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

using spec_builders::movement;

TrajectorySpec min_jerk(double duration_s = 1.0, double start_s = 0.0) {
  return movement(TrajectoryKind::min_jerk, {0.0, 0.0, 0.0}, {0.1, 0.0, 0.0}, duration_s, start_s);
}

TrajectorySpec superposition(std::vector<TrajectorySpec> components, double start_s = 0.0) {
  TrajectorySpec s;
  s.kind = TrajectoryKind::superposition;
  s.components = std::move(components);
  s.start_s = start_s;
  return s;
}

// The rejection of `spec`, which must fail.
Error rejection(const TrajectorySpec& spec, const std::string& path = "") {
  auto r = compile_trajectory(spec, path);
  EXPECT_FALSE(r.ok()) << "accepted";
  if (r.ok()) return {};
  EXPECT_EQ(r.error().code, "invalid_field");
  // Every message starts with the field it names.
  EXPECT_EQ(r.error().message.rfind(r.error().field, 0), 0u) << r.error().message;
  return r.error();
}

bool contains(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST(TrajectoryCompiler, OneMovementIsOneAbsoluteSegment) {
  const struct {
    TrajectoryKind kind;
    Shape shape;
  } cases[] = {{TrajectoryKind::min_jerk, Shape::min_jerk},
               {TrajectoryKind::tau7, Shape::tau7},
               {TrajectoryKind::up_and_over, Shape::up_and_over},
               {TrajectoryKind::quintic, Shape::quintic}};
  for (const auto& c : cases) {
    TrajectorySpec spec = movement(c.kind, {0.1, 0.2, 0.3}, {0.0, -0.1, 0.2}, 1.5);
    spec.mid_velocity_ratio = 0.8;
    spec.height_m = 0.05;
    auto r = compile_trajectory(spec, "spec");
    ASSERT_TRUE(r.ok()) << r.error().message;
    ASSERT_EQ(r->size(), 1u);
    const TrajectorySegment& s = (*r)[0];
    EXPECT_EQ(s.shape, c.shape) << to_string(c.kind);
    EXPECT_EQ(s.start_s, 0.0);
    EXPECT_EQ(s.duration_s, 1.5);
    EXPECT_EQ(s.time_map.duration_s(), 1.5);
    EXPECT_FALSE(s.relative);
    EXPECT_FALSE(s.progress_driven);
    EXPECT_TRUE(s.starts_at_rest);
    EXPECT_TRUE(s.ends_at_rest);
    EXPECT_EQ(s.from, Eigen::Vector3d(0.1, 0.2, 0.3));
    EXPECT_EQ(s.to, Eigen::Vector3d(0.0, -0.1, 0.2));
    EXPECT_EQ(s.field, "spec");
    if (c.kind == TrajectoryKind::tau7 || c.kind == TrajectoryKind::up_and_over) {
      EXPECT_EQ(s.tau7.mid_velocity_ratio(), 0.8);
    }
    if (c.kind == TrajectoryKind::up_and_over) {
      EXPECT_EQ(s.height_m, 0.05);
    } else {
      EXPECT_EQ(s.height_m, 0.0);  // height applies only to up_and_over
    }
    if (c.kind == TrajectoryKind::quintic) {
      EXPECT_EQ(s.quintic.duration_s(), 1.5);
    }
  }
}

TEST(TrajectoryCompiler, QuinticKeepsItsBoundaryRates) {
  TrajectorySpec spec = movement(TrajectoryKind::quintic, {0, 0, 0}, {0.1, 0, 0}, 1.0);
  spec.from.v = Eigen::Vector3d(0.2, 0.0, 0.0);
  auto r = compile_trajectory(spec, "");
  ASSERT_TRUE(r.ok());
  EXPECT_FALSE((*r)[0].starts_at_rest);
  EXPECT_TRUE((*r)[0].ends_at_rest);
  EXPECT_EQ((*r)[0].field, "");
}

TEST(TrajectoryCompiler, ProgressMapMarksTheSegment) {
  TrajectorySpec spec = min_jerk(2.0);
  spec.time_map.kind = TimeMapKind::progress;
  auto r = compile_trajectory(spec, "");
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE((*r)[0].progress_driven);
}

TEST(TrajectoryCompiler, SuperpositionFlattensNestedComponentsInOrder) {
  const TrajectorySpec spec = superposition({
      min_jerk(1.0, 0.0),
      superposition({min_jerk(0.5, 0.2), superposition({min_jerk(0.4, 0.1)}, 0.3)}, 0.5),
      min_jerk(0.7, 0.25),
  });
  auto r = compile_trajectory(spec, "spec");
  ASSERT_TRUE(r.ok()) << r.error().message;
  ASSERT_EQ(r->size(), 4u);
  const auto& s = *r;
  EXPECT_EQ(s[0].field, "spec.components[0]");
  EXPECT_EQ(s[1].field, "spec.components[1].components[0]");
  EXPECT_EQ(s[2].field, "spec.components[1].components[1].components[0]");
  EXPECT_EQ(s[3].field, "spec.components[2]");
  EXPECT_DOUBLE_EQ(s[0].start_s, 0.0);
  EXPECT_DOUBLE_EQ(s[1].start_s, 0.5 + 0.2);
  EXPECT_DOUBLE_EQ(s[2].start_s, 0.5 + 0.3 + 0.1);
  EXPECT_DOUBLE_EQ(s[3].start_s, 0.25);
  EXPECT_DOUBLE_EQ(s[1].duration_s, 0.5);
  EXPECT_DOUBLE_EQ(s[2].duration_s, 0.4);
  EXPECT_FALSE(s[0].relative);
  EXPECT_TRUE(s[1].relative);
  EXPECT_TRUE(s[2].relative);
  EXPECT_TRUE(s[3].relative);
}

TEST(TrajectoryCompiler, FirstComponentOfANestedFirstSuperpositionIsAbsolute) {
  auto r =
      compile_trajectory(superposition({superposition({min_jerk(), min_jerk()}), min_jerk()}), "");
  ASSERT_TRUE(r.ok());
  ASSERT_EQ(r->size(), 3u);
  EXPECT_FALSE((*r)[0].relative);
  EXPECT_TRUE((*r)[1].relative);
  EXPECT_TRUE((*r)[2].relative);
  EXPECT_EQ((*r)[0].field, "components[0].components[0]");
}

TEST(TrajectoryCompiler, RejectsNonFiniteOrFarPositionsNamingTheField) {
  TrajectorySpec spec = min_jerk();
  spec.from.p.x() = kNaN;
  Error e = rejection(spec);
  EXPECT_EQ(e.field, "from");
  EXPECT_TRUE(contains(e.message, "from[0]")) << e.message;
  EXPECT_TRUE(contains(e.message, "finite")) << e.message;

  spec = min_jerk();
  spec.to.p.z() = 100.5;
  e = rejection(spec, "spec");
  EXPECT_EQ(e.field, "spec.to");
  EXPECT_TRUE(contains(e.message, "spec.to[2]")) << e.message;

  spec = min_jerk();
  spec.to.p.y() = -std::numeric_limits<double>::infinity();
  EXPECT_EQ(rejection(spec).field, "to");
}

TEST(TrajectoryCompiler, QuinticBoundaryFieldsAreNamedWithTheirState) {
  TrajectorySpec spec = movement(TrajectoryKind::quintic, {0, 0, 0}, {0.1, 0, 0}, 1.0);
  spec.from.p.y() = kNaN;
  EXPECT_EQ(rejection(spec).field, "from.p");
  spec.from.p.y() = 0.0;
  spec.from.v.x() = 101.0;
  EXPECT_EQ(rejection(spec).field, "from.v");
  spec.from.v.x() = 0.0;
  spec.to.a.z() = kNaN;
  EXPECT_EQ(rejection(spec).field, "to.a");
  spec.to.a.z() = 2e4;
  EXPECT_EQ(rejection(spec).field, "to.a");
  // A movement that is not a quintic ignores the rates.
  spec.kind = TrajectoryKind::min_jerk;
  EXPECT_TRUE(compile_trajectory(spec, "").ok());
}

TEST(TrajectoryCompiler, RejectsDurationsThatAreNotPositiveOrOutOfRange) {
  TrajectorySpec spec = min_jerk(0.0);
  Error e = rejection(spec);
  EXPECT_EQ(e.field, "duration_s");
  EXPECT_EQ(e.message, "duration_s: 0 must be greater than 0 s");
  e = rejection(min_jerk(-1.5));
  EXPECT_EQ(e.field, "duration_s");
  EXPECT_EQ(e.message, "duration_s: -1.5 must be greater than 0 s");
  EXPECT_EQ(rejection(min_jerk(kNaN)).field, "duration_s");
  EXPECT_EQ(rejection(min_jerk(std::numeric_limits<double>::infinity())).field, "duration_s");
  e = rejection(min_jerk(1e-4));
  EXPECT_EQ(e.field, "duration_s");
  EXPECT_TRUE(contains(e.message, "[0.001, 3600]")) << e.message;
  EXPECT_EQ(rejection(min_jerk(3600.5)).field, "duration_s");
  EXPECT_TRUE(compile_trajectory(min_jerk(TrajectoryLimits::kMinDurationS), "").ok());
  EXPECT_TRUE(compile_trajectory(min_jerk(TrajectoryLimits::kMaxDurationS), "").ok());
}

TEST(TrajectoryCompiler, RejectsMidVelocityRatiosThatReverseTheMovement) {
  for (TrajectoryKind kind : {TrajectoryKind::tau7, TrajectoryKind::up_and_over}) {
    for (double r : {-0.01, 35.0 / 32.0 + 1e-9, 2.0, kNaN}) {
      TrajectorySpec spec = movement(kind, {0, 0, 0}, {0.1, 0, 0}, 1.0);
      spec.mid_velocity_ratio = r;
      const Error e = rejection(spec, "spec");
      EXPECT_EQ(e.field, "spec.mid_velocity_ratio") << r;
      EXPECT_TRUE(contains(e.message, "[0, 1.09375]")) << e.message;
    }
    for (double r : {0.0, 35.0 / 32.0}) {
      TrajectorySpec spec = movement(kind, {0, 0, 0}, {0.1, 0, 0}, 1.0);
      spec.mid_velocity_ratio = r;
      EXPECT_TRUE(compile_trajectory(spec, "").ok()) << r;
    }
  }
  // min_jerk has no mid velocity ratio to check.
  TrajectorySpec spec = min_jerk();
  spec.mid_velocity_ratio = 5.0;
  EXPECT_TRUE(compile_trajectory(spec, "").ok());
}

TEST(TrajectoryCompiler, RejectsHeightsOutOfRange) {
  TrajectorySpec spec = movement(TrajectoryKind::up_and_over, {0, 0, 0}, {0.1, 0, 0}, 1.0);
  for (double h : {10.5, -10.5, kNaN}) {
    spec.height_m = h;
    EXPECT_EQ(rejection(spec).field, "height_m") << h;
  }
  spec.height_m = -0.1;  // a dip is allowed
  EXPECT_TRUE(compile_trajectory(spec, "").ok());
}

TEST(TrajectoryCompiler, RejectsANonMonotonicQuadraticMap) {
  TrajectorySpec spec = min_jerk(2.0);
  spec.time_map.kind = TimeMapKind::quadratic;
  spec.time_map.b_per_s = 5.0;
  Error e = rejection(spec);
  EXPECT_EQ(e.field, "time_map.b_per_s");
  EXPECT_EQ(e.message,
            "time_map.b_per_s: 5 is outside [0, 2] for duration_s 2 (tau must be monotonic)");
  e = rejection(superposition({min_jerk(), spec}), "spec");
  EXPECT_EQ(e.field, "spec.components[1].time_map.b_per_s");
}

TEST(TrajectoryCompiler, RejectsATimeMapThatWouldChangeAMovingQuintic) {
  TrajectorySpec spec = movement(TrajectoryKind::quintic, {0, 0, 0}, {0.1, 0, 0}, 1.0);
  spec.to.a = Eigen::Vector3d(0.0, 1.0, 0.0);
  for (TimeMapKind kind : {TimeMapKind::quadratic, TimeMapKind::progress}) {
    spec.time_map.kind = kind;
    spec.time_map.b_per_s = 1.0;
    const Error e = rejection(spec);
    EXPECT_EQ(e.field, "time_map.kind");
    EXPECT_TRUE(contains(e.message, to_string(kind))) << e.message;
  }
  spec.to.a.setZero();
  spec.time_map.kind = TimeMapKind::quadratic;
  EXPECT_TRUE(compile_trajectory(spec, "").ok());
}

TEST(TrajectoryCompiler, RejectsStartTimeAtTheTopLevel) {
  EXPECT_EQ(rejection(min_jerk(1.0, 0.5)).field, "start_s");
  EXPECT_EQ(rejection(superposition({min_jerk()}, 0.5), "spec").field, "spec.start_s");
}

TEST(TrajectoryCompiler, RejectsAnEmptySuperposition) {
  const Error e = rejection(superposition({}));
  EXPECT_EQ(e.field, "components");
  EXPECT_EQ(e.message, "components must have at least one component");
  EXPECT_EQ(rejection(superposition({min_jerk(), superposition({}, 0.1)})).field,
            "components[1].components");
}

TEST(TrajectoryCompiler, RejectsComponentStartTimesOutOfRange) {
  EXPECT_EQ(rejection(superposition({min_jerk(1.0, -0.1)})).field, "components[0].start_s");
  EXPECT_EQ(rejection(superposition({min_jerk(), min_jerk(1.0, kNaN)})).field,
            "components[1].start_s");
  EXPECT_EQ(rejection(superposition({min_jerk(), min_jerk(1.0, 3601.0)})).field,
            "components[1].start_s");
}

TEST(TrajectoryCompiler, RejectsASuperpositionEndingAfterTheDurationLimit) {
  const Error e = rejection(superposition({min_jerk(), min_jerk(1000.0, 3000.0)}));
  EXPECT_EQ(e.field, "components");
  EXPECT_TRUE(contains(e.message, "4000")) << e.message;
}

TEST(TrajectoryCompiler, RejectsProgressInsideASuperposition) {
  TrajectorySpec progress = min_jerk();
  progress.time_map.kind = TimeMapKind::progress;
  EXPECT_EQ(rejection(superposition({min_jerk(), progress})).field, "components[1].time_map.kind");
  EXPECT_EQ(rejection(superposition({progress})).field, "components[0].time_map.kind");
}

TEST(TrajectoryCompiler, LimitsTheNumberOfComponentsNestedOnesIncluded) {
  const std::size_t max = TrajectoryLimits::kMaxComponents;
  std::vector<TrajectorySpec> full(max, min_jerk());
  EXPECT_TRUE(compile_trajectory(superposition(full), "").ok());
  full.push_back(min_jerk());
  const Error e = rejection(superposition(full));
  EXPECT_EQ(e.field, "components");
  EXPECT_TRUE(contains(e.message, std::to_string(max))) << e.message;
  // Two nested halves that together exceed it.
  const std::vector<TrajectorySpec> half(max / 2 + 1, min_jerk());
  EXPECT_FALSE(
      compile_trajectory(superposition({superposition(half), superposition(half)}), "").ok());
}

TEST(TrajectoryCompiler, LimitsTheNestingDepth) {
  auto nest = [](int levels) {
    TrajectorySpec spec = min_jerk();
    for (int i = 0; i < levels; ++i) spec = superposition({spec});
    return spec;
  };
  EXPECT_TRUE(compile_trajectory(nest(TrajectoryLimits::kMaxNesting), "").ok());
  const Error e = rejection(nest(TrajectoryLimits::kMaxNesting + 1));
  EXPECT_EQ(e.field, "components[0].components[0].components[0].components[0]");
  EXPECT_TRUE(contains(e.message, std::to_string(TrajectoryLimits::kMaxNesting))) << e.message;
}

TEST(TrajectoryCompiler, ALaterComponentMustStartAtRest) {
  TrajectorySpec moving = movement(TrajectoryKind::quintic, {0, 0, 0}, {0.1, 0, 0}, 1.0, 0.5);
  moving.from.v = Eigen::Vector3d(0.1, 0.0, 0.0);
  Error e = rejection(superposition({min_jerk(2.0), moving}), "spec");
  EXPECT_EQ(e.field, "spec.components[1].from");
  moving.from.v.setZero();
  moving.from.a = Eigen::Vector3d(0.0, 0.0, -0.3);
  e = rejection(superposition({min_jerk(2.0), moving}));
  EXPECT_EQ(e.field, "components[1].from");
  // The first component may start moving: its state is the path's own start state.
  moving.start_s = 0.0;
  EXPECT_TRUE(compile_trajectory(superposition({moving, min_jerk(2.0)}), "").ok());
}

TEST(TrajectoryCompiler, OnlyTheLastEndingComponentMayEndMoving) {
  TrajectorySpec moving = movement(TrajectoryKind::quintic, {0, 0, 0}, {0.1, 0, 0}, 1.0);
  moving.to.v = Eigen::Vector3d(0.0, 0.1, 0.0);
  Error e = rejection(superposition({moving, min_jerk(2.0, 0.0)}));
  EXPECT_EQ(e.field, "components[0].to");
  EXPECT_TRUE(contains(e.message, "components[0].to")) << e.message;
  // Ending with the superposition is fine, whether first or later.
  EXPECT_TRUE(compile_trajectory(superposition({moving, min_jerk(0.5, 0.5)}), "").ok());
  TrajectorySpec later = moving;
  later.start_s = 1.5;
  EXPECT_TRUE(compile_trajectory(superposition({min_jerk(2.0), later}), "").ok());
  later.start_s = 0.5;
  EXPECT_EQ(rejection(superposition({min_jerk(2.0), later})).field, "components[1].to");
  // A single movement may end moving.
  EXPECT_TRUE(compile_trajectory(moving, "").ok());
}

TEST(TrajectoryCompiler, ErrorsInsideComponentsNameTheirPath) {
  TrajectorySpec bad = min_jerk();
  bad.duration_s = 0.0;
  EXPECT_EQ(rejection(superposition({min_jerk(), min_jerk(), bad}), "plan.spec").field,
            "plan.spec.components[2].duration_s");
  EXPECT_EQ(rejection(superposition({min_jerk(), superposition({min_jerk(), bad})})).field,
            "components[1].components[1].duration_s");
}

}  // namespace
}  // namespace bead::engine
