#include "engine/sim/simulated_haptic_master.hpp"

#include <ode/ode.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>

#include "engine/device/workspace.hpp"
#include "engine/sim/arm_placement.hpp"

namespace bead::engine {

namespace {

constexpr double kGravity = 9.81;
// The base and the column carriage only have to be light next to the virtual mass: they add
// 1% to the vertical and (through their small inertia) the tangential apparent mass.
constexpr double kLightBodyMassKg = 0.02;
constexpr double kLightBodySizeM = 0.05;
constexpr double kEffectorRadiusM = 0.03;  // inertia of the end-effector body: a small sphere
constexpr double kMinVirtualMassKg = 0.05;
constexpr double kUpperArmRadiusM = 0.045;
constexpr double kForearmRadiusM = 0.035;
constexpr double kMaxElbowFlexionRad = 2.6;  // ~150 degrees
// Relaxed arm: the elbow hangs down and a little out to the right (a right arm).
const Eigen::Vector3d kElbowHint(0.0, 0.5, -1.0);

Eigen::Vector3d to_eigen(const dReal* v) {
  return {v[0], v[1], v[2]};
}

// The nearest workspace point in cylinder coordinates (each one clamped to its range), with the
// mapping of engine/device/workspace.hpp. A non-finite point maps to the workspace centre.
CylinderCoordinates clamp_to_workspace(const RobotConfig& robot, const Eigen::Vector3d& p) {
  CylinderCoordinates c = to_cylinder(robot, p.allFinite() ? p : Eigen::Vector3d::Zero());
  c.radius_m = std::clamp(c.radius_m, robot.radial_min_m, robot.radial_max_m);
  c.rotation_rad =
      std::clamp(c.rotation_rad, -robot.base_rotation_limit_rad, robot.base_rotation_limit_rad);
  c.height_m = std::clamp(c.height_m, -robot.vertical_travel_m, robot.vertical_travel_m);
  return c;
}

Eigen::Vector3d to_cartesian(const RobotConfig& robot, const CylinderCoordinates& c) {
  return {robot.radial_centre_m() - c.radius_m * std::cos(c.rotation_rad),
          c.radius_m * std::sin(c.rotation_rad), c.height_m};
}

void set_rotation_z(dBodyID body, double angle_rad) {
  dMatrix3 r;
  dRFromAxisAndAngle(r, 0.0, 0.0, 1.0, angle_rad);
  dBodySetRotation(body, r);
}

// A body whose local z axis runs from `from` to `to`, centred between them.
dBodyID create_segment(dWorldID world, const Eigen::Vector3d& from, const Eigen::Vector3d& to,
                       double mass_kg, double radius_m) {
  dBodyID body = dBodyCreate(world);
  const Eigen::Vector3d axis = to - from;
  const Eigen::Vector3d centre = 0.5 * (from + to);
  dMass m;
  dMassSetCylinderTotal(&m, mass_kg, 3, radius_m, std::max(axis.norm(), 1e-3));
  dBodySetMass(body, &m);
  dBodySetPosition(body, centre.x(), centre.y(), centre.z());
  dMatrix3 r;
  dRFromZAxis(r, axis.x(), axis.y(), axis.z());
  dBodySetRotation(body, r);
  return body;
}

// A velocity motor with target speed zero, unlimited force and CFM = 1/c is a viscous damper c
// on the post-step velocity (ODE manual: CFM = 1 / (h kp + kd) with kp = 0), i.e. an implicit
// damper that stays stable for any c and step. c <= 0 leaves the motor off.
void set_motor_damping(dJointID lmotor, double damping) {
  for (int i = 0; i < 3; ++i) {
    const int group = i * dParamGroup;
    dJointSetLMotorParam(lmotor, group + dParamVel, 0.0);
    if (damping > 0.0 && std::isfinite(damping)) {
      dJointSetLMotorParam(lmotor, group + dParamFMax, dInfinity);
      dJointSetLMotorParam(lmotor, group + dParamCFM, 1.0 / damping);
    } else {
      dJointSetLMotorParam(lmotor, group + dParamFMax, 0.0);
    }
  }
}

}  // namespace

struct SimulatedHapticMaster::World {
  RobotConfig robot;
  PatientArmConfig arm;

  dWorldID world = nullptr;
  // The world's own threading implementation: worlds otherwise share ODE's global default
  // one, whose job lists are not safe when control workers step different worlds at once
  // ("ODE INTERNAL ERROR 1: assertion current_job->m_dependencies_count != 0").
  dThreadingImplementationID threading = nullptr;
  dBodyID base = nullptr;
  dBodyID carriage = nullptr;
  dBodyID effector = nullptr;
  dJointID damper = nullptr;

  dBodyID upper_arm = nullptr;
  dBodyID forearm = nullptr;
  dJointID coupling = nullptr;
  dJointFeedback coupling_feedback{};
  Eigen::Vector3d wrist_in_forearm = Eigen::Vector3d::Zero();  // coupling point, forearm frame
  Eigen::Vector3d elbow_in_upper_arm = Eigen::Vector3d::Zero();
  dJointID elbow_hinge = nullptr;
  double upper_arm_axial_inertia = 0.0;     // kg m^2, about the segment's centre
  double forearm_transverse_inertia = 0.0;  // kg m^2, about the segment's centre

  Eigen::Vector3d command_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d patient_force_n = Eigen::Vector3d::Zero();
  Eigen::Vector3d interaction_n = Eigen::Vector3d::Zero();
  bool enabled = false;
  bool coupled = false;
  bool broke_away = false;

  World(const RobotConfig& robot_config, const PatientArmConfig& arm_config)
      : robot(robot_config), arm(arm_config) {}
  ~World() {
    if (world != nullptr) {
      dWorldSetStepThreadingImplementation(world, nullptr, nullptr);
      dWorldDestroy(world);
    }
    if (threading != nullptr) dThreadingFreeImplementation(threading);
  }
  World(const World&) = delete;
  World& operator=(const World&) = delete;

  void build_robot(const CylinderCoordinates& start);
  void build_arm(const Eigen::Vector3d& wrist_target);
  void apply_arm_joint_damping(double dt_s);
  void reserve_step_memory();
};

// Three bodies: the base turns about the column (hinge to the static world), the carriage slides
// vertically on the base, the end effector slides radially on the carriage and carries the
// virtual mass. The joints are built with the arm at the workspace centre (theta = 0, z = 0,
// r = radial_centre_m) so that the joint coordinates are measured from there and the stops are
// the workspace limits; the bodies are then moved to the start configuration.
void SimulatedHapticMaster::World::build_robot(const CylinderCoordinates& start) {
  // The column stands one mid-range radius in front of the workspace centre, so in the
  // reference configuration the end effector is at the origin.
  const double column_x = robot.radial_centre_m();
  const double r_centre = robot.radial_centre_m();

  dMass m;
  base = dBodyCreate(world);
  dMassSetBoxTotal(&m, kLightBodyMassKg, kLightBodySizeM, kLightBodySizeM, kLightBodySizeM);
  dBodySetMass(base, &m);
  dBodySetPosition(base, column_x, 0.0, 0.0);

  carriage = dBodyCreate(world);
  dBodySetMass(carriage, &m);
  dBodySetPosition(carriage, column_x, 0.0, 0.0);

  effector = dBodyCreate(world);
  dMassSetSphereTotal(&m, std::max(robot.virtual_mass_kg, kMinVirtualMassKg), kEffectorRadiusM);
  dBodySetMass(effector, &m);
  dBodySetPosition(effector, column_x - r_centre, 0.0, 0.0);

  for (dBodyID b : {base, carriage, effector}) dBodySetGravityMode(b, 0);

  dJointID hinge = dJointCreateHinge(world, nullptr);
  dJointAttach(hinge, base, nullptr);
  dJointSetHingeAnchor(hinge, column_x, 0.0, 0.0);
  dJointSetHingeAxis(hinge, 0.0, 0.0, 1.0);
  dJointSetHingeParam(hinge, dParamLoStop, -robot.base_rotation_limit_rad);
  dJointSetHingeParam(hinge, dParamHiStop, robot.base_rotation_limit_rad);

  dJointID vertical = dJointCreateSlider(world, nullptr);
  dJointAttach(vertical, carriage, base);
  dJointSetSliderAxis(vertical, 0.0, 0.0, 1.0);
  dJointSetSliderParam(vertical, dParamLoStop, -robot.vertical_travel_m);
  dJointSetSliderParam(vertical, dParamHiStop, robot.vertical_travel_m);

  // Axis -x: the slider position is r - r_centre.
  dJointID radial = dJointCreateSlider(world, nullptr);
  dJointAttach(radial, effector, carriage);
  dJointSetSliderAxis(radial, -1.0, 0.0, 0.0);
  dJointSetSliderParam(radial, dParamLoStop, robot.radial_min_m - r_centre);
  dJointSetSliderParam(radial, dParamHiStop, robot.radial_max_m - r_centre);

  // Admittance damping on the end effector, isotropic in the base frame.
  damper = dJointCreateLMotor(world, nullptr);
  dJointAttach(damper, effector, nullptr);
  dJointSetLMotorNumAxes(damper, 3);
  dJointSetLMotorAxis(damper, 0, 0, 1.0, 0.0, 0.0);
  dJointSetLMotorAxis(damper, 1, 0, 0.0, 1.0, 0.0);
  dJointSetLMotorAxis(damper, 2, 0, 0.0, 0.0, 1.0);
  set_motor_damping(damper, robot.virtual_damping_ns_per_m);

  // A positive rotation (toward +y) turns the arm clockwise seen from above, about -z.
  for (dBodyID b : {base, carriage, effector}) set_rotation_z(b, -start.rotation_rad);
  dBodySetPosition(carriage, column_x, 0.0, start.height_m);
  const Eigen::Vector3d p = to_cartesian(robot, start);
  dBodySetPosition(effector, p.x(), p.y(), p.z());
}

// Upper arm and forearm+hand as uniform rods, shoulder ball joint to the static world (the
// torso), elbow hinge with anatomical stops, and the orthosis as a ball joint between the end
// effector and the wrist whose joint feedback is the force sensor.
void SimulatedHapticMaster::World::build_arm(const Eigen::Vector3d& wrist_target) {
  const ArmPlacement p =
      place_two_link_arm(arm.shoulder_position_m, wrist_target, arm.upper_arm_length_m,
                         arm.forearm_length_m, kElbowHint);
  upper_arm = create_segment(world, p.shoulder, p.elbow, arm.upper_arm_mass_kg, kUpperArmRadiusM);
  forearm = create_segment(world, p.elbow, p.wrist, arm.forearm_mass_kg, kForearmRadiusM);

  dJointID shoulder = dJointCreateBall(world, nullptr);
  dJointAttach(shoulder, upper_arm, nullptr);
  dJointSetBallAnchor(shoulder, p.shoulder.x(), p.shoulder.y(), p.shoulder.z());

  dJointID elbow = dJointCreateHinge(world, nullptr);
  dJointAttach(elbow, upper_arm, forearm);
  dJointSetHingeAnchor(elbow, p.elbow.x(), p.elbow.y(), p.elbow.z());
  dJointSetHingeAxis(elbow, p.elbow_axis.x(), p.elbow_axis.y(), p.elbow_axis.z());
  // About elbow_axis the hinge angle grows with flexion and is zero as placed.
  const Eigen::Vector3d u1 = p.elbow - p.shoulder;
  const Eigen::Vector3d u2 = p.wrist - p.elbow;
  const double flexion = std::atan2(u1.cross(u2).norm(), u1.dot(u2));
  dJointSetHingeParam(elbow, dParamLoStop, -flexion);
  dJointSetHingeParam(elbow, dParamHiStop, std::max(kMaxElbowFlexionRad - flexion, 0.0));

  elbow_hinge = elbow;
  dMass m;
  dBodyGetMass(upper_arm, &m);
  upper_arm_axial_inertia = m.I[2 * 4 + 2];  // local z is the segment's long axis
  dBodyGetMass(forearm, &m);
  forearm_transverse_inertia = m.I[0];

  // The coupling is anchored at the end effector; when the start is out of the arm's reach
  // that point lies beyond the (straight) forearm's end rather than at its tip.
  const dReal* e = dBodyGetPosition(effector);
  coupling = dJointCreateBall(world, nullptr);
  dJointAttach(coupling, effector, forearm);
  dJointSetBallAnchor(coupling, e[0], e[1], e[2]);
  dJointSetFeedback(coupling, &coupling_feedback);
  dVector3 local;
  dBodyGetPosRelPoint(forearm, e[0], e[1], e[2], local);
  wrist_in_forearm = to_eigen(local);
  dBodyGetPosRelPoint(upper_arm, p.elbow.x(), p.elbow.y(), p.elbow.z(), local);
  elbow_in_upper_arm = to_eigen(local);
  coupled = true;
}

// Passive joint viscosity as torques from the velocities of the last step. Unlike motor rows in
// the ODE solve (which added ~45% to the step time) this is explicit, so the coefficient is
// limited to a quarter of the bound c dt / I < 2 for the smallest inertia it acts on: the upper
// arm spinning about its own axis for the shoulder, the forearm's transverse axis for the elbow.
void SimulatedHapticMaster::World::apply_arm_joint_damping(double dt_s) {
  const double c = arm.joint_damping_nms_per_rad;
  if (!(c > 0.0)) return;
  const double c_shoulder = std::min(c, 0.5 * upper_arm_axial_inertia / dt_s);
  const double c_elbow = std::min(c, 0.5 * forearm_transverse_inertia / dt_s);
  const Eigen::Vector3d w_upper = to_eigen(dBodyGetAngularVel(upper_arm));
  const Eigen::Vector3d w_fore = to_eigen(dBodyGetAngularVel(forearm));
  dVector3 a;
  dJointGetHingeAxis(elbow_hinge, a);
  const Eigen::Vector3d axis = to_eigen(a);
  const Eigen::Vector3d shoulder_torque = -c_shoulder * w_upper;
  const Eigen::Vector3d elbow_torque = -c_elbow * (w_fore - w_upper).dot(axis) * axis;
  const Eigen::Vector3d on_upper = shoulder_torque - elbow_torque;
  dBodyAddTorque(upper_arm, on_upper.x(), on_upper.y(), on_upper.z());
  dBodyAddTorque(forearm, elbow_torque.x(), elbow_torque.y(), elbow_torque.z());
}

// ODE allocates its step working memory on the first dWorldStep. Take that step here, at
// construction, and put every body back where it was, so that no tick ever allocates.
void SimulatedHapticMaster::World::reserve_step_memory() {
  struct Saved {
    dBodyID body;
    dMatrix3 rotation;
    dVector3 position, linear_velocity, angular_velocity;
  };
  Saved saved[5] = {};
  int n = 0;
  for (dBodyID b : {base, carriage, effector, upper_arm, forearm}) {
    if (b == nullptr) continue;
    Saved& s = saved[n++];
    s.body = b;
    std::copy_n(dBodyGetRotation(b), 12, s.rotation);
    std::copy_n(dBodyGetPosition(b), 3, s.position);
    std::copy_n(dBodyGetLinearVel(b), 3, s.linear_velocity);
    std::copy_n(dBodyGetAngularVel(b), 3, s.angular_velocity);
  }
  dWorldStep(world, 1e-3);
  for (int i = 0; i < n; ++i) {
    const Saved& s = saved[i];
    dBodySetRotation(s.body, s.rotation);
    dBodySetPosition(s.body, s.position[0], s.position[1], s.position[2]);
    dBodySetLinearVel(s.body, s.linear_velocity[0], s.linear_velocity[1], s.linear_velocity[2]);
    dBodySetAngularVel(s.body, s.angular_velocity[0], s.angular_velocity[1], s.angular_velocity[2]);
  }
  coupling_feedback = dJointFeedback{};
}

SimulatedHapticMaster::SimulatedHapticMaster(const RobotConfig& robot, const PatientArmConfig& arm,
                                             const Eigen::Vector3d& start_position_m)
    : world_(std::make_unique<World>(robot, arm)) {
  ode_thread_init();
  World& w = *world_;
  w.world = dWorldCreate();
  w.threading = dThreadingAllocateSelfThreadedImplementation();
  dWorldSetStepThreadingImplementation(w.world, dThreadingImplementationGetFunctions(w.threading),
                                       w.threading);
  dWorldSetGravity(w.world, 0.0, 0.0, -kGravity);
  // One thread, no island parallelism: bit-for-bit reproducible stepping.
  dWorldSetStepIslandsProcessingMaxThreadCount(w.world, 1);
  // Working memory well above what this world needs (its rows grow when stops engage), so the
  // block reserved by the first step is never reallocated.
  dWorldStepReserveInfo reserve{};
  reserve.struct_size = sizeof(reserve);
  reserve.reserve_factor = 1.5f;
  reserve.reserve_minimum = 256u * 1024u;
  dWorldSetStepMemoryReservationPolicy(w.world, &reserve);

  const CylinderCoordinates start = clamp_to_workspace(robot, start_position_m);
  w.build_robot(start);
  if (arm.attached) w.build_arm(to_cartesian(robot, start));
  w.reserve_step_memory();
}

SimulatedHapticMaster::~SimulatedHapticMaster() = default;

DeviceState SimulatedHapticMaster::read() const {
  const World& w = *world_;
  DeviceState s;
  s.position = to_eigen(dBodyGetPosition(w.effector));
  s.velocity = to_eigen(dBodyGetLinearVel(w.effector));
  s.interaction_force = w.interaction_n;
  s.enabled = w.enabled;
  s.coupled = w.coupled;
  return s;
}

void SimulatedHapticMaster::command_force(const Eigen::Vector3d& force_n) {
  // Defence in depth behind apply_safety_limits: the device never exceeds its own cap and
  // treats a non-finite command as zero.
  const double cap = world_->robot.device_force_cap_n();
  const double magnitude = force_n.norm();
  if (!std::isfinite(magnitude) || !(cap > 0.0)) {
    world_->command_n.setZero();
  } else if (magnitude > cap) {
    world_->command_n = force_n * (cap / magnitude);
  } else {
    world_->command_n = force_n;
  }
}

void SimulatedHapticMaster::set_patient_force(const Eigen::Vector3d& force_n) {
  world_->patient_force_n = force_n.allFinite() ? force_n : Eigen::Vector3d::Zero();
}

void SimulatedHapticMaster::world_step_only(double dt_s) {
  World& w = *world_;
  // Only the weight support, so that the world stays in the state the tick keeps it in (an
  // unsupported arm would sink onto its joint limits, a different and dearer problem).
  if (w.forearm != nullptr) {
    const double support = std::clamp(w.arm.weight_support, 0.0, 1.0) * kGravity;
    dBodyAddForce(w.upper_arm, 0.0, 0.0, support * w.arm.upper_arm_mass_kg);
    dBodyAddForce(w.forearm, 0.0, 0.0, support * w.arm.forearm_mass_kg);
  }
  dWorldStep(w.world, dt_s);
}

void SimulatedHapticMaster::step(double dt_s) {
  World& w = *world_;
  w.broke_away = false;
  if (!(dt_s > 0.0) || !std::isfinite(dt_s)) return;

  if (w.enabled) dBodyAddForce(w.effector, w.command_n.x(), w.command_n.y(), w.command_n.z());
  if (w.forearm != nullptr) {
    const double support = std::clamp(w.arm.weight_support, 0.0, 1.0) * kGravity;
    dBodyAddForce(w.upper_arm, 0.0, 0.0, support * w.arm.upper_arm_mass_kg);
    dBodyAddForce(w.forearm, 0.0, 0.0, support * w.arm.forearm_mass_kg);
    const Eigen::Vector3d& f = w.patient_force_n;
    const Eigen::Vector3d& q = w.wrist_in_forearm;
    dBodyAddForceAtRelPos(w.forearm, f.x(), f.y(), f.z(), q.x(), q.y(), q.z());
    w.apply_arm_joint_damping(dt_s);
  }

  dWorldStep(w.world, dt_s);

  if (!w.coupled) {
    w.interaction_n.setZero();
    return;
  }
  // f1 is what the coupling joint applies to its first body, the end effector.
  w.interaction_n = to_eigen(w.coupling_feedback.f1);
  if (!(w.interaction_n.norm() <= w.arm.breakaway_force_n)) {
    dJointDisable(w.coupling);
    w.coupled = false;
    w.broke_away = true;
  }
}

void SimulatedHapticMaster::set_enabled(bool enabled) {
  World& w = *world_;
  if (w.enabled == enabled) return;
  w.enabled = enabled;
  set_motor_damping(w.damper,
                    enabled ? w.robot.virtual_damping_ns_per_m : w.robot.brake_damping_ns_per_m);
}

Eigen::Vector3d SimulatedHapticMaster::hand_position() const {
  const World& w = *world_;
  if (w.forearm == nullptr) return to_eigen(dBodyGetPosition(w.effector));
  const Eigen::Vector3d& q = w.wrist_in_forearm;
  dVector3 p;
  dBodyGetRelPointPos(w.forearm, q.x(), q.y(), q.z(), p);
  return to_eigen(p);
}

bool SimulatedHapticMaster::broke_away() const {
  return world_->broke_away;
}

ArmPose SimulatedHapticMaster::arm_pose() const {
  const World& w = *world_;
  ArmPose pose;
  if (w.forearm == nullptr) return pose;
  pose.shoulder = w.arm.shoulder_position_m;
  const Eigen::Vector3d& e = w.elbow_in_upper_arm;
  dVector3 p;
  dBodyGetRelPointPos(w.upper_arm, e.x(), e.y(), e.z(), p);
  pose.elbow = to_eigen(p);
  pose.wrist = hand_position();
  return pose;
}

}  // namespace bead::engine
