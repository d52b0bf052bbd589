#include "engine/sim/patient_motor.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

#include "allocation_counter.hpp"
#include "engine/sim/ball.hpp"
#include "engine/sim/simulated_haptic_master.hpp"

namespace bead::engine {
namespace {

constexpr double kDt = 0.001;

PatientCue reach_cue() {
  PatientCue cue;
  cue.id = 0;
  cue.start_s = 1.0;
  cue.target = Eigen::Vector3d(0.1, 0.0, 0.0);
  cue.duration_s = 1.0;
  return cue;
}

TEST(PatientMotor, ALimpPatientWithoutToneOrTremorPushesNothing) {
  PatientMotor motor{PatientModel{}};
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d f =
        motor.force(i * kDt, kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, 0, 0), reach_cue());
    ASSERT_EQ(f, Eigen::Vector3d::Zero()) << i;
  }
}

TEST(PatientMotor, WaitsItsReactionTimeThenPushesTowardTheTarget) {
  PatientModel model;
  model.strength = 1.0;
  model.reaction_time_s = 0.25;
  PatientMotor motor(model);
  const PatientCue cue = reach_cue();
  const Eigen::Vector3d hand = Eigen::Vector3d::Zero();
  // Before the cue and during the reaction time: nothing.
  for (double t = 0.0; t < cue.start_s + 0.25 - 1e-9; t += kDt)
    ASSERT_EQ(motor.force(t, kDt, hand, Eigen::Vector3d::Zero(), cue), Eigen::Vector3d::Zero());
  // Then it follows its own min-jerk plan from where the hand is: at rest at first (the plan
  // starts at the hand), pushing toward the target as the plan moves on while the hand stays.
  (void)motor.force(cue.start_s + 0.25, kDt, hand, Eigen::Vector3d::Zero(), cue);  // plans
  const Eigen::Vector3d later =
      motor.force(cue.start_s + 0.25 + 0.5, kDt, hand, Eigen::Vector3d::Zero(), cue);
  EXPECT_GT(later.x(), 1.0);
  EXPECT_NEAR(later.y(), 0.0, 1e-12);
  EXPECT_NEAR(later.z(), 0.0, 1e-12);
}

TEST(PatientMotor, ThePushIsBoundedByStrength) {
  for (double strength : {0.1, 0.5, 1.0}) {
    PatientModel model;
    model.strength = strength;
    model.reaction_time_s = 0.0;
    PatientMotor motor(model);
    PatientCue cue = reach_cue();
    cue.target = Eigen::Vector3d(0.6, 0.0, 0.0);  // far: the tracking spring saturates
    cue.start_s = 0.0;
    double peak = 0.0;
    for (int i = 0; i < 2000; ++i)
      peak = std::max(
          peak,
          motor.force(i * kDt, kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), cue).norm());
    EXPECT_NEAR(peak, strength * model.max_force_n, 1e-9) << strength;
  }
}

TEST(PatientMotor, ToneResistsVelocity) {
  PatientModel model;
  model.tone_ns_per_m = 12.0;
  PatientMotor motor(model);
  const Eigen::Vector3d v(0.2, -0.1, 0.05);
  const Eigen::Vector3d f = motor.force(0.5, kDt, Eigen::Vector3d::Zero(), v, PatientCue{});
  EXPECT_LT((f + 12.0 * v).norm(), 1e-12);
}

TEST(PatientMotor, TremorHasItsAmplitudeAndFrequencyAlongOneDirection) {
  PatientModel model;
  model.tremor = {2.5, 6.0};
  model.seed = 11;
  PatientMotor motor(model);
  const Eigen::Vector3d dir = motor.tremor_direction();
  EXPECT_NEAR(dir.norm(), 1.0, 1e-12);
  double peak = 0.0;
  int sign_changes = 0;
  double previous = 0.0;
  for (int i = 0; i < 2000; ++i) {  // 2 s
    const Eigen::Vector3d f =
        motor.force(i * kDt, kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), PatientCue{});
    EXPECT_LT((f - f.dot(dir) * dir).norm(), 1e-12);  // along the direction only
    const double along = f.dot(dir);
    peak = std::max(peak, std::abs(along));
    if (i > 0 && (along > 0) != (previous > 0)) ++sign_changes;
    previous = along;
  }
  EXPECT_NEAR(peak, 2.5, 0.01);
  EXPECT_NEAR(sign_changes, 2 * 6 * 2, 1);  // two zero crossings per cycle
}

TEST(PatientMotor, FatigueWearsStrengthDownWithPushingTime) {
  PatientModel model;
  model.strength = 0.8;
  model.fatigue_per_min = 0.5;  // half the strength per minute of pushing
  model.reaction_time_s = 0.0;
  PatientMotor motor(model);
  PatientCue cue = reach_cue();
  cue.start_s = 0.0;
  cue.target = Eigen::Vector3d(0.5, 0.0, 0.0);
  for (int i = 0; i < 30000; ++i)  // 30 s pushing against a hand that does not move
    motor.force(i * kDt, kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), cue);
  EXPECT_NEAR(motor.pushing_s(), 30.0, 0.05);  // less the first ms of a push under 0.5 N
  EXPECT_NEAR(motor.effective_strength(), 0.8 * (1.0 - 0.5 * 0.5), 1e-3);
  const double f =
      motor.force(30.0, kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), cue).norm();
  EXPECT_NEAR(f, motor.effective_strength() * model.max_force_n, 1e-3);
}

TEST(PatientMotor, ScriptedAndRandomIntent) {
  PatientModel scripted;
  scripted.intent.targets = {1, 0, 2};
  PatientMotor a(scripted);
  EXPECT_EQ(a.choose(3), 1);
  EXPECT_EQ(a.choose(3), 0);
  EXPECT_EQ(a.choose(3), 2);
  EXPECT_EQ(a.choose(3), 2);  // the last repeats
  EXPECT_EQ(a.choose(2), 1);  // clamped to what is offered
  EXPECT_EQ(a.choose(1), 0);

  PatientModel random;
  random.intent.random = true;
  random.seed = 3;
  PatientMotor r1(random);
  PatientMotor r2(random);
  std::vector<int> counts(4, 0);
  for (int i = 0; i < 4000; ++i) {
    const int c = r1.choose(4);
    ASSERT_EQ(c, r2.choose(4));  // the same seed, the same choices
    ASSERT_GE(c, 0);
    ASSERT_LT(c, 4);
    ++counts[static_cast<std::size_t>(c)];
  }
  for (int n : counts) EXPECT_NEAR(n, 1000, 150);
}

TEST(PatientMotor, TheSameSeedGivesTheSameForcesAndAnotherSeedOtherTremor) {
  PatientModel model;
  model.strength = 0.6;
  model.tremor = {1.0, 5.0};
  model.seed = 42;
  PatientMotor a(model);
  PatientMotor b(model);
  model.seed = 43;
  PatientMotor c(model);
  bool differs = false;
  for (int i = 0; i < 3000; ++i) {
    const Eigen::Vector3d hand(0.001 * std::sin(i * 0.01), 0.0, 0.0);
    const Eigen::Vector3d fa = a.force(i * kDt, kDt, hand, Eigen::Vector3d::Zero(), reach_cue());
    const Eigen::Vector3d fb = b.force(i * kDt, kDt, hand, Eigen::Vector3d::Zero(), reach_cue());
    const Eigen::Vector3d fc = c.force(i * kDt, kDt, hand, Eigen::Vector3d::Zero(), reach_cue());
    ASSERT_EQ(fa, fb) << i;
    differs = differs || fa != fc;
  }
  EXPECT_TRUE(differs);
}

struct Catch {
  bool caught = false;
  double first_peak_speed = 0.0;
  double pmv_speed = 0.0;  // the lowest hand speed after the first peak, before the catch
};

// A ball thrown past the hand at 0.12 m from where it starts; the patient's arm on the device
// (enabled, no commanded force) is the only thing that can move the hand to it.
Catch throw_ball(double strength) {
  ode_thread_init();
  SimulatedHapticMaster device(RobotConfig{}, PatientArmConfig{}, Eigen::Vector3d::Zero());
  device.set_enabled(true);
  PatientModel model;
  model.strength = strength;
  model.reaction_time_s = 0.2;
  PatientMotor motor(model);
  BallConfig ball_config;
  const Eigen::Vector3d pass(0.0, 0.12, 0.0);
  const double flight_s = 1.0;
  ball_config.position = Eigen::Vector3d(1.2, 0.5, 0.2);
  ball_config.velocity =
      (pass - ball_config.position - 0.5 * flight_s * flight_s * ball_config.gravity) / flight_s;
  Ball ball(ball_config);
  PatientCue cue;
  cue.id = 0;
  cue.target = pass;
  cue.has_ball = true;
  cue.ball = ball_config;
  Catch out;
  bool past_peak = false;
  for (int i = 0; i < 1500 && !ball.caught(); ++i) {
    const DeviceState s = device.read();
    device.set_patient_force(motor.force(i * kDt, kDt, s.position, s.velocity, cue));
    device.command_force(Eigen::Vector3d::Zero());
    device.step(kDt);
    ball.step(kDt, device.read().position);
    const double speed = device.read().velocity.norm();
    if (!past_peak && speed > out.first_peak_speed) out.first_peak_speed = speed;
    if (!past_peak && out.first_peak_speed > 0.05 && speed < 0.9 * out.first_peak_speed) {
      past_peak = true;
      out.pmv_speed = speed;
    }
    if (past_peak) out.pmv_speed = std::min(out.pmv_speed, speed);
  }
  out.caught = ball.caught();
  return out;
}

TEST(PatientMotor, CatchesABallWithAPredictiveThenACorrectiveSubMovement) {
  const Catch healthy = throw_ball(1.0);
  EXPECT_TRUE(healthy.caught);
  // Fligge: the predictive sub-movement slows to a point of minimal velocity before the
  // corrective one.
  EXPECT_GT(healthy.first_peak_speed, 0.1);
  EXPECT_LT(healthy.pmv_speed, 0.6 * healthy.first_peak_speed);
  EXPECT_FALSE(throw_ball(0.0).caught);  // a limp arm leaves the hand where the ball misses it
}

// A point mass of 2 kg moved by the patient's push alone from the workspace centre (the hand on
// a frictionless device), for `seconds`; the forces of each tick are kept.
struct Driven {
  Eigen::Vector3d end = Eigen::Vector3d::Zero();
  double farthest_m = 0.0;  // from the centre
  std::vector<Eigen::Vector3d> forces;
};

Driven drive_point_mass(const PatientModel& model, const PatientCue& cue, double seconds) {
  constexpr double kMassKg = 2.0;
  PatientMotor motor(model);
  Driven out;
  Eigen::Vector3d x = Eigen::Vector3d::Zero();
  Eigen::Vector3d v = Eigen::Vector3d::Zero();
  const int steps = static_cast<int>(seconds / kDt);
  for (int i = 0; i < steps; ++i) {
    const Eigen::Vector3d f = motor.force(i * kDt, kDt, x, v, cue);
    out.forces.push_back(f);
    v += f / kMassKg * kDt;
    x += v * kDt;
    out.farthest_m = std::max(out.farthest_m, x.norm());
  }
  out.end = x;
  return out;
}

PatientModel reaching_patient(double reach_m) {
  PatientModel model;
  model.strength = 1.0;
  model.reaction_time_s = 0.0;
  model.reach_m = reach_m;
  return model;
}

PatientCue far_cue() {
  PatientCue cue = reach_cue();
  cue.start_s = 0.0;
  cue.target = Eigen::Vector3d(0.12, 0.09, 0.0);  // 0.15 m from the centre
  return cue;
}

TEST(PatientMotor, AShortReachTakesTheHandOnlyAsFarAsItReaches) {
  const PatientCue cue = far_cue();
  const Eigen::Vector3d toward = cue.target.normalized();
  const Driven short_reach = drive_point_mass(reaching_patient(0.06), cue, 4.0);
  // Aimed along the way to the target, but only 0.06 m from the centre.
  EXPECT_NEAR(short_reach.end.norm(), 0.06, 1e-3) << short_reach.end.transpose();
  EXPECT_NEAR((short_reach.end - 0.06 * toward).norm(), 0.0, 1e-3) << short_reach.end.transpose();
  // On the way it goes no farther (the plan ends at rest; the hand overshoots by under 5 mm).
  EXPECT_LT(short_reach.farthest_m, 0.065);

  // A hand put at the target after the movement is pulled back toward the reach's end:
  // tracking stiffness x (0.06 - 0.15) m along the way.
  PatientMotor motor(reaching_patient(0.06));
  Eigen::Vector3d f = Eigen::Vector3d::Zero();
  for (int i = 0; i < 2000; ++i)  // plans at once, at the centre; the movement takes 1 s
    f = motor.force(i * kDt, kDt, i == 0 ? Eigen::Vector3d::Zero() : cue.target,
                    Eigen::Vector3d::Zero(), cue);
  const PatientModel defaults;
  const double expected = defaults.tracking_stiffness_n_per_m * (0.06 - 0.15);
  EXPECT_NEAR(f.dot(toward), expected, 1e-6) << f.transpose();
  EXPECT_NEAR((f - f.dot(toward) * toward).norm(), 0.0, 1e-9) << f.transpose();
}

TEST(PatientMotor, TheUnlimitedReachLeavesTheMovementAsItWas) {
  EXPECT_EQ(PatientModel{}.reach_m, kUnlimitedReachM);
  const PatientCue cue = far_cue();
  const Driven unlimited = drive_point_mass(reaching_patient(kUnlimitedReachM), cue, 4.0);
  EXPECT_NEAR((unlimited.end - cue.target).norm(), 0.0, 1e-3) << unlimited.end.transpose();
  // A reach longer than the target's distance changes nothing, tick for tick.
  const Driven longer = drive_point_mass(reaching_patient(0.5), cue, 4.0);
  ASSERT_EQ(longer.forces.size(), unlimited.forces.size());
  for (std::size_t i = 0; i < longer.forces.size(); ++i)
    ASSERT_EQ(longer.forces[i], unlimited.forces[i]) << i;
  // Nor does one exactly as long as it.
  const Driven exact = drive_point_mass(reaching_patient(0.15), cue, 4.0);
  EXPECT_NEAR((exact.end - cue.target).norm(), 0.0, 1e-3) << exact.end.transpose();
  // A target inside a short reach is reached.
  PatientCue near = cue;
  near.target = Eigen::Vector3d(0.04, -0.03, 0.0);  // 0.05 m
  const Driven inside = drive_point_mass(reaching_patient(0.06), near, 4.0);
  EXPECT_NEAR((inside.end - near.target).norm(), 0.0, 1e-3) << inside.end.transpose();
}

// A shaped movement (an up-and-over's or a superposition's path) is followed only as far as
// the patient reaches, like a straight reach.
TEST(PatientMotor, AShortReachAlsoLimitsAShapedMovement) {
  const Trajectory shelf =
      Trajectory::min_jerk(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.12, 0.09, 0.0), 1.0);
  PatientCue cue = far_cue();
  cue.path = &shelf;
  const Driven shaped = drive_point_mass(reaching_patient(0.06), cue, 4.0);
  // Following the path along the edge of its reach the hand swings out a little (the patient's
  // own tracking spring); without the limit it goes to 0.15 m.
  EXPECT_LT(shaped.farthest_m, 0.07) << shaped.end.transpose();
  EXPECT_LT(shaped.end.norm(), 0.065) << shaped.end.transpose();
}

TEST(PatientMotor, ForceAllocatesNothing) {
  PatientModel model;
  model.strength = 1.0;
  model.tremor = {1.0, 5.0};
  model.tone_ns_per_m = 5.0;
  PatientMotor motor(model);
  const bead::testing::ScopedAllocationCount allocations;
  for (int i = 0; i < 3000; ++i) {
    PatientCue cue = reach_cue();
    cue.id = i / 1000;  // new cues re-plan
    (void)motor.force(i * kDt, kDt, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero(), cue);
  }
  EXPECT_EQ(allocations.count(), 0);
}

}  // namespace
}  // namespace bead::engine
