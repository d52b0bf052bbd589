#include "engine/sim/simulated_haptic_master.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <new>
#include <vector>

#include "allocation_counter.hpp"
#include "engine/control/bead_spring.hpp"
#include "engine/control/safety_limits.hpp"
#include "engine/device/workspace.hpp"
#include "engine/trajectory/trajectory.hpp"

namespace bead::engine {
namespace {

constexpr double kDt = 0.001;

PatientArmConfig no_patient() {
  PatientArmConfig arm;
  arm.attached = false;
  return arm;
}

// The bead spring holding the end effector on `bead`, as a session's tick would command it.
void hold_bead(SimulatedHapticMaster& device, const TrajectoryPoint& bead) {
  device.command_force(bead_spring_force(BeadSpringConfig{}, bead, device.read()));
  device.step(kDt);
}

TEST(SimulatedHapticMaster, StartsAtTheStartPositionDisabledAndAtRest) {
  const Eigen::Vector3d start(0.1, 0.15, 0.05);
  SimulatedHapticMaster device(RobotConfig{}, PatientArmConfig{}, start);
  const DeviceState s = device.read();
  EXPECT_LT((s.position - start).norm(), 1e-12);
  EXPECT_EQ(s.velocity, Eigen::Vector3d::Zero());
  EXPECT_FALSE(s.enabled);
  EXPECT_TRUE(s.coupled);
  EXPECT_LT((device.hand_position() - start).norm(), 1e-12);
}

TEST(SimulatedHapticMaster, ClampsAStartOutsideTheWorkspaceIntoIt) {
  const RobotConfig robot;
  SimulatedHapticMaster device(robot, no_patient(), Eigen::Vector3d(0.5, -0.6, 0.9));
  EXPECT_EQ(workspace_violation(robot, device.read().position, -1e-9), "");
  EXPECT_FALSE(device.read().coupled);  // no patient attached
}

TEST(SimulatedHapticMaster, ArmIsPlacedByInverseKinematicsElbowDown) {
  const PatientArmConfig arm;
  SimulatedHapticMaster device(RobotConfig{}, arm, Eigen::Vector3d::Zero());
  const ArmPose pose = device.arm_pose();
  EXPECT_LT((pose.shoulder - arm.shoulder_position_m).norm(), 1e-12);
  EXPECT_NEAR((pose.elbow - pose.shoulder).norm(), arm.upper_arm_length_m, 1e-9);
  EXPECT_NEAR((pose.wrist - pose.elbow).norm(), arm.forearm_length_m, 1e-9);
  EXPECT_LT(pose.wrist.norm(), 1e-12);
  // Below the shoulder-wrist line and out to the right of it.
  const Eigen::Vector3d mid = 0.5 * (pose.shoulder + pose.wrist);
  EXPECT_LT(pose.elbow.z(), mid.z() - 0.05);
  EXPECT_GT(pose.elbow.y(), mid.y());
}

TEST(SimulatedHapticMaster, ConstantForceReachesTerminalVelocityOfTheDamper) {
  RobotConfig robot;
  robot.virtual_damping_ns_per_m = 50.0;
  SimulatedHapticMaster device(robot, no_patient(), Eigen::Vector3d(-0.15, 0.0, 0.0));
  device.set_enabled(true);
  const Eigen::Vector3d force(10.0, 0.0, 0.0);
  for (int i = 0; i < 500; ++i) {
    device.command_force(force);
    device.step(kDt);
  }
  const DeviceState s = device.read();
  const double expected = force.x() / robot.virtual_damping_ns_per_m;
  EXPECT_NEAR(s.velocity.x(), expected, 0.01 * expected);
  EXPECT_LT(std::abs(s.velocity.y()) + std::abs(s.velocity.z()), 1e-9);
  EXPECT_GT(s.position.x(), -0.15 + 0.08);
}

// Issue 4: with full weight support and no commanded force the limp arm and the device stay
// where they were placed: the arm hangs at rest.
TEST(SimulatedHapticMaster, ALimpArmWithFullWeightSupportHangsAtRestAtZeroForce) {
  PatientArmConfig arm;
  arm.weight_support = 1.0;
  const Eigen::Vector3d start(0.05, -0.04, 0.02);
  SimulatedHapticMaster device(RobotConfig{}, arm, start);
  device.set_enabled(true);
  for (int i = 0; i < 3000; ++i) {  // 3 s
    device.command_force(Eigen::Vector3d::Zero());
    device.step(kDt);
  }
  const DeviceState s = device.read();
  EXPECT_TRUE(s.coupled);
  EXPECT_LT((s.position - start).norm(), 1e-3);
  EXPECT_LT(s.velocity.norm(), 1e-4);
  EXPECT_LT(s.interaction_force.norm(), 0.5);
}

TEST(SimulatedHapticMaster, DampingIsImplicitAndStableForAnyCoefficient) {
  // Explicit damping at 1 kHz would diverge for b > 2 m / dt = 4000 N s/m.
  RobotConfig robot;
  robot.virtual_damping_ns_per_m = 20000.0;
  SimulatedHapticMaster device(robot, no_patient(), Eigen::Vector3d::Zero());
  device.set_enabled(true);
  double previous = 0.0;
  for (int i = 0; i < 200; ++i) {
    device.command_force(Eigen::Vector3d(0.0, 0.0, 40.0));
    device.step(kDt);
    const double v = device.read().velocity.z();
    EXPECT_GE(v, previous - 1e-15);  // monotone approach, no overshoot
    EXPECT_LE(v, 40.0 / 20000.0 * (1.0 + 1e-9));
    previous = v;
  }
  EXPECT_NEAR(previous, 40.0 / 20000.0, 1e-9);
}

TEST(SimulatedHapticMaster, DisabledDeviceIgnoresTheCommand) {
  SimulatedHapticMaster device(RobotConfig{}, no_patient(), Eigen::Vector3d::Zero());
  for (int i = 0; i < 100; ++i) {
    device.command_force(Eigen::Vector3d(50.0, 0.0, 0.0));
    device.step(kDt);
  }
  EXPECT_EQ(device.read().position, Eigen::Vector3d::Zero());
  device.set_enabled(true);
  device.step(kDt);
  EXPECT_GT(device.read().velocity.x(), 0.0);
  device.set_enabled(false);
  const double v = device.read().velocity.x();
  device.step(kDt);
  EXPECT_LT(device.read().velocity.x(), v);  // only the damper acts now
}

// How far the end effector is past the workspace boundary (negative: inside), in metres.
double past_the_limits(const RobotConfig& robot, const Eigen::Vector3d& p) {
  const CylinderCoordinates c = to_cylinder(robot, p);
  return std::max({robot.radial_min_m - c.radius_m, c.radius_m - robot.radial_max_m,
                   c.radius_m * (std::abs(c.rotation_rad) - robot.base_rotation_limit_rad),
                   std::abs(c.height_m) - robot.vertical_travel_m});
}

// Pushed by the full 100 N (through the safety limits, so at up to the 1 m/s speed cap) into
// every face and a corner. ODE engages a stop at the start of the step that finds the joint past
// it, so the impact overshoots by up to one step of travel (v dt = 1 mm) before the stop pushes
// it back; pressed against the stop it then stays on it.
TEST(SimulatedHapticMaster, JointStopsHoldTheWorkspaceLimits) {
  const RobotConfig robot;
  const SafetyLimits limits = device_safety_limits(robot);
  const std::vector<Eigen::Vector3d> pushes = {{100, 0, 0},  {-100, 0, 0}, {0, 100, 0},
                                               {0, -100, 0}, {0, 0, 100},  {0, 0, -100},
                                               {70, 50, -50}};
  for (const Eigen::Vector3d& push : pushes) {
    SimulatedHapticMaster device(robot, no_patient(), Eigen::Vector3d::Zero());
    device.set_enabled(true);
    double worst = -1.0;
    double worst_pressed = -1.0;
    for (int i = 0; i < 1500; ++i) {
      device.command_force(apply_safety_limits(limits, device.read(), push).force_n);
      device.step(kDt);
      const double past = past_the_limits(robot, device.read().position);
      worst = std::max(worst, past);
      if (i >= 1000) worst_pressed = std::max(worst_pressed, std::abs(past));
    }
    EXPECT_LT(worst, 1.2e-3) << "push " << push.transpose();
    EXPECT_LT(worst_pressed, 1e-4) << "push " << push.transpose();
    EXPECT_LT(device.read().velocity.norm(), 1e-3) << "push " << push.transpose();
  }
}

TEST(SimulatedHapticMaster, BaseRotationFollowsTheWorkspaceConvention) {
  // Pushing toward +y from the centre swings the arm to +rotation until the stop.
  const RobotConfig robot;
  SimulatedHapticMaster device(robot, no_patient(), Eigen::Vector3d::Zero());
  device.set_enabled(true);
  for (int i = 0; i < 1500; ++i) {
    device.command_force(Eigen::Vector3d(0.0, 60.0, 0.0));
    device.step(kDt);
  }
  const CylinderCoordinates c = to_cylinder(robot, device.read().position);
  EXPECT_NEAR(c.rotation_rad, robot.base_rotation_limit_rad, 2e-3);
}

// Second differences of the sensor over a run: a period-2 oscillation (what a stiff coupling
// integrated explicitly rings with) shows up as large second differences and as alternating
// first differences.
struct Smoothness {
  double max_second_difference_n = 0.0;
  int alternations = 0;  // ticks whose first difference flips sign against the previous one
  double max_force_n = 0.0;
};

Smoothness smoothness(const std::vector<Eigen::Vector3d>& f, double noise_n) {
  Smoothness s;
  for (std::size_t k = 1; k + 1 < f.size(); ++k) {
    const Eigen::Vector3d d0 = f[k] - f[k - 1];
    const Eigen::Vector3d d1 = f[k + 1] - f[k];
    s.max_second_difference_n = std::max(s.max_second_difference_n, (d1 - d0).norm());
    if (d0.norm() > noise_n && d1.norm() > noise_n && d0.dot(d1) < 0.0) ++s.alternations;
  }
  for (const Eigen::Vector3d& x : f) s.max_force_n = std::max(s.max_force_n, x.norm());
  return s;
}

TEST(SimulatedHapticMaster, ForceSensorIsSmoothWithALimpArmHeldStill) {
  PatientArmConfig arm;
  arm.weight_support = 0.5;  // half the arm's weight rests on the robot
  const Eigen::Vector3d start(0.0, 0.05, 0.0);
  SimulatedHapticMaster device(RobotConfig{}, arm, start);
  device.set_enabled(true);
  TrajectoryPoint bead;
  bead.position = start;
  std::vector<Eigen::Vector3d> forces;
  for (int i = 0; i < 3000; ++i) {
    hold_bead(device, bead);
    if (i >= 100) forces.push_back(device.read().interaction_force);
  }
  const Smoothness s = smoothness(forces, 1e-3);
  EXPECT_LT(s.max_second_difference_n, 0.05);
  EXPECT_EQ(s.alternations, 0);
  // The sensor carries part of the arm's weight: a downward pull of a few newtons.
  const Eigen::Vector3d last = forces.back();
  EXPECT_LT(last.z(), -2.0);
  EXPECT_LT(last.norm(), 20.0);
  EXPECT_TRUE(device.read().coupled);
}

TEST(SimulatedHapticMaster, ForceSensorIsSmoothDuringAPassiveReach) {
  SimulatedHapticMaster device(RobotConfig{}, PatientArmConfig{}, Eigen::Vector3d::Zero());
  device.set_enabled(true);
  const Trajectory reach =
      Trajectory::min_jerk(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.12, 0.0, 0.0), 1.5);
  std::vector<Eigen::Vector3d> forces;
  for (int i = 0; i < 2000; ++i) {
    hold_bead(device, reach.at(i * kDt));
    forces.push_back(device.read().interaction_force);
  }
  const Smoothness s = smoothness(forces, 1e-3);
  EXPECT_LT(s.max_second_difference_n, 0.1);
  EXPECT_EQ(s.alternations, 0);
  EXPECT_LT(s.max_force_n, 10.0);
  EXPECT_GT(s.max_force_n, 0.5);  // the limp arm is being carried: the sensor sees it
}

// A wrist started near full reach of the arm, pulled away from the shoulder: once the arm is
// straight the coupling carries the whole pull.
TEST(SimulatedHapticMaster, OrthosisBreaksAwayAbove60N) {
  const PatientArmConfig arm;
  const double reach = arm.upper_arm_length_m + arm.forearm_length_m;
  const Eigen::Vector3d dir = (-arm.shoulder_position_m).normalized();
  const Eigen::Vector3d start = arm.shoulder_position_m + (reach - 0.01) * dir;
  const RobotConfig robot;
  ASSERT_EQ(workspace_violation(robot, arm.shoulder_position_m + reach * dir, 0.01), "");

  RobotConfig heavy = robot;
  heavy.virtual_damping_ns_per_m = 200.0;  // keeps the effector slow until the arm is straight
  SimulatedHapticMaster device(heavy, arm, start);
  device.set_enabled(true);
  double pull = 0.0;
  int broke_at = -1;
  double sensor_before = 0.0;
  for (int i = 0; i < 6000 && broke_at < 0; ++i) {
    pull = std::min(20.0 * i * kDt, 50.0);  // ramp to 50 N and hold it for a while
    if (i >= 4000) pull = 50.0 + 20.0 * (i - 4000) * kDt;
    sensor_before = device.read().interaction_force.norm();
    device.command_force(pull * dir);
    device.step(kDt);
    if (i == 3999) {
      EXPECT_TRUE(device.read().coupled);
      EXPECT_NEAR(device.read().interaction_force.norm(), 50.0, 1.0);
      // The straight arm holds the end effector back, toward the shoulder.
      EXPECT_LT(device.read().interaction_force.dot(dir), -49.0);
    }
    if (device.broke_away()) broke_at = i;
  }
  ASSERT_GE(broke_at, 4000);
  EXPECT_NEAR(pull, 60.0, 1.0);
  EXPECT_LE(sensor_before, 60.0);
  const DeviceState at_break = device.read();
  EXPECT_FALSE(at_break.coupled);
  EXPECT_GT(at_break.interaction_force.norm(), 60.0);  // the tick that broke it reports the spike

  device.step(kDt);
  EXPECT_FALSE(device.broke_away());  // an event of one step
  EXPECT_FALSE(device.read().coupled);
  EXPECT_EQ(device.read().interaction_force, Eigen::Vector3d::Zero());
}

TEST(SimulatedHapticMaster, ElbowDoesNotHyperextendWhenTheArmIsPulledStraight) {
  PatientArmConfig arm;
  arm.breakaway_force_n = 1e9;  // about the elbow here, not the orthosis
  const Eigen::Vector3d dir = (-arm.shoulder_position_m).normalized();
  SimulatedHapticMaster device(RobotConfig{}, arm, Eigen::Vector3d::Zero());
  const ArmPose initial = device.arm_pose();
  const Eigen::Vector3d axis = (initial.wrist - initial.shoulder).normalized();
  const Eigen::Vector3d bend0 = initial.elbow - initial.shoulder;
  const Eigen::Vector3d side = (bend0 - bend0.dot(axis) * axis).normalized();
  device.set_enabled(true);
  double min_flexion = 10.0;
  for (int i = 0; i < 3000 && device.read().coupled; ++i) {
    device.command_force(
        apply_safety_limits(device_safety_limits(RobotConfig{}), device.read(), 40.0 * dir)
            .force_n);
    device.step(kDt);
    const ArmPose p = device.arm_pose();
    const Eigen::Vector3d u1 = p.elbow - p.shoulder;
    const Eigen::Vector3d u2 = p.wrist - p.elbow;
    const double flexion = std::atan2(u1.cross(u2).norm(), u1.dot(u2));
    min_flexion = std::min(min_flexion, flexion);
    // The elbow stays on its side of the shoulder-wrist line (never flips through).
    const Eigen::Vector3d a = (p.wrist - p.shoulder).normalized();
    EXPECT_GT((u1 - u1.dot(a) * a).dot(side), -2e-3) << "tick " << i;
  }
  // It did get (nearly) straight: with the stop's sign reversed the elbow could not extend
  // past twice its initial flexion minus 150 degrees (~40 degrees here).
  EXPECT_LT(min_flexion, 0.1);
}

struct Trace {
  std::vector<Eigen::Vector3d> position, velocity, force, hand;
};

Trace run_reach() {
  SimulatedHapticMaster device(RobotConfig{}, PatientArmConfig{}, Eigen::Vector3d::Zero());
  device.set_enabled(true);
  const Trajectory reach =
      Trajectory::min_jerk(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.1, -0.05, 0.08), 1.0);
  Trace t;
  for (int i = 0; i < 1200; ++i) {
    hold_bead(device, reach.at(i * kDt));
    const DeviceState s = device.read();
    t.position.push_back(s.position);
    t.velocity.push_back(s.velocity);
    t.force.push_back(s.interaction_force);
    t.hand.push_back(device.hand_position());
  }
  return t;
}

TEST(SimulatedHapticMaster, IsDeterministicBitForBit) {
  const Trace a = run_reach();
  const Trace b = run_reach();
  ASSERT_EQ(a.position.size(), b.position.size());
  for (std::size_t i = 0; i < a.position.size(); ++i) {
    ASSERT_EQ(a.position[i], b.position[i]) << "tick " << i;
    ASSERT_EQ(a.velocity[i], b.velocity[i]) << "tick " << i;
    ASSERT_EQ(a.force[i], b.force[i]) << "tick " << i;
    ASSERT_EQ(a.hand[i], b.hand[i]) << "tick " << i;
  }
}

// ODE's own step memory comes from malloc and is reserved at construction; this checks that the
// tick path (read, command, step, sensor, hand) never reaches operator new, from the first tick.
TEST(SimulatedHapticMaster, TicksAllocateNothing) {
  SimulatedHapticMaster device(RobotConfig{}, PatientArmConfig{}, Eigen::Vector3d::Zero());
  device.set_enabled(true);
  const Trajectory reach =
      Trajectory::min_jerk(Eigen::Vector3d::Zero(), Eigen::Vector3d(0.12, 0.0, 0.0), 1.0);

  const bead::testing::ScopedAllocationCount allocations;
  for (int i = 0; i < 1000; ++i) {
    hold_bead(device, reach.at(i * kDt));
    (void)device.hand_position();
    (void)device.arm_pose();
    (void)device.broke_away();
  }
  for (int i = 0; i < 500; ++i) {  // into the stops, until the orthosis breaks away
    device.command_force(Eigen::Vector3d(100.0, 100.0, -100.0));
    device.step(kDt);
  }
  EXPECT_EQ(allocations.count(), 0);
}

TEST(SimulatedHapticMaster, IgnoresNonFiniteCommandsAndSteps) {
  SimulatedHapticMaster device(RobotConfig{}, PatientArmConfig{}, Eigen::Vector3d::Zero());
  device.set_enabled(true);
  device.command_force(Eigen::Vector3d(std::nan(""), 0.0, 0.0));
  device.step(kDt);
  device.step(std::nan(""));
  device.step(-1.0);
  EXPECT_TRUE(device.read().position.allFinite());
  EXPECT_LT(device.read().position.norm(), 1e-9);
}

TEST(SimulatedHapticMaster, CapsTheCommandAtTheDeviceCap) {
  RobotConfig robot;
  robot.virtual_damping_ns_per_m = 0.0;
  SimulatedHapticMaster device(robot, no_patient(), Eigen::Vector3d::Zero());
  device.set_enabled(true);
  device.command_force(Eigen::Vector3d(0.0, 0.0, 1e6));
  device.step(kDt);
  // One step of the capped 100 N on the 2 kg (+ light carriage) mass.
  EXPECT_NEAR(device.read().velocity.z(), robot.force_cap_n / robot.virtual_mass_kg * kDt, 1e-3);
}

}  // namespace
}  // namespace bead::engine
