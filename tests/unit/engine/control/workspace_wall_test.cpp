#include "engine/control/workspace_wall.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "engine/device/workspace.hpp"

namespace bead::engine {
namespace {

const RobotConfig kRobot;
const WorkspaceWallConfig kWall;  // 0.01 m band, 2000 N/m, 50 N s/m outward

// The point at cylinder coordinates (r, theta, z) of the workspace (robot_config.hpp).
Eigen::Vector3d at(double r, double theta, double z) {
  return {kRobot.radial_centre_m() - r * std::cos(theta), r * std::sin(theta), z};
}

TEST(WorkspaceWall, IdleInsideTheBand) {
  const WallForce w =
      workspace_wall_force(kRobot, kWall, Eigen::Vector3d::Zero(), Eigen::Vector3d(0.5, 0.5, 0.5));
  EXPECT_EQ(w.force_n, Eigen::Vector3d::Zero());
  EXPECT_EQ(w.penetration_m, 0.0);
}

TEST(WorkspaceWall, EachFacePushesInwardWithTheSpringOfItsDepth) {
  const double depth = 0.004;
  const double r_mid = kRobot.radial_centre_m();
  struct Case {
    const char* face;
    Eigen::Vector3d position;
    Eigen::Vector3d inward;
  };
  const double lim = kRobot.base_rotation_limit_rad;
  const double theta_in = (kWall.margin_m - depth) / r_mid;  // arc distance from the limit
  const Case cases[] = {
      {"inner radius", at(kRobot.radial_min_m + kWall.margin_m - depth, 0.0, 0.0),
       Eigen::Vector3d(-1, 0, 0)},
      {"outer radius", at(kRobot.radial_max_m - kWall.margin_m + depth, 0.0, 0.0),
       Eigen::Vector3d(1, 0, 0)},
      {"top", at(r_mid, 0.0, kRobot.vertical_travel_m - kWall.margin_m + depth),
       Eigen::Vector3d(0, 0, -1)},
      {"bottom", at(r_mid, 0.0, -kRobot.vertical_travel_m + kWall.margin_m - depth),
       Eigen::Vector3d(0, 0, 1)},
      {"positive rotation", at(r_mid, lim - theta_in, 0.0),
       -Eigen::Vector3d(std::sin(lim - theta_in), std::cos(lim - theta_in), 0.0)},
      {"negative rotation", at(r_mid, -lim + theta_in, 0.0),
       Eigen::Vector3d(std::sin(-lim + theta_in), std::cos(-lim + theta_in), 0.0)},
  };
  for (const Case& c : cases) {
    const WallForce w = workspace_wall_force(kRobot, kWall, c.position, Eigen::Vector3d::Zero());
    EXPECT_NEAR(w.penetration_m, depth, 1e-9) << c.face;
    EXPECT_LT((w.force_n - kWall.stiffness_n_per_m * depth * c.inward).norm(), 1e-6) << c.face;
    // Moving outward adds the damper; moving inward does not.
    const Eigen::Vector3d out = -0.2 * c.inward;
    const WallForce moving_out = workspace_wall_force(kRobot, kWall, c.position, out);
    EXPECT_NEAR(moving_out.force_n.dot(c.inward),
                kWall.stiffness_n_per_m * depth + kWall.damping_ns_per_m * 0.2, 1e-6)
        << c.face;
    const WallForce moving_in = workspace_wall_force(kRobot, kWall, c.position, -out);
    EXPECT_LT((moving_in.force_n - w.force_n).norm(), 1e-9) << c.face;
  }
}

TEST(WorkspaceWall, BeyondTheLimitItKeepsPushingInward) {
  const Eigen::Vector3d p = at(kRobot.radial_max_m + 0.01, 0.0, 0.0);
  const WallForce w = workspace_wall_force(kRobot, kWall, p, Eigen::Vector3d::Zero());
  EXPECT_NEAR(w.penetration_m, kWall.margin_m + 0.01, 1e-9);
  EXPECT_GT(w.force_n.x(), 0.0);  // toward the column axis at x = +0.46 is +x here
}

TEST(WorkspaceWall, NonFiniteInputGivesNoForce) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const WallForce w =
      workspace_wall_force(kRobot, kWall, Eigen::Vector3d(nan, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_EQ(w.force_n, Eigen::Vector3d::Zero());
  EXPECT_EQ(w.penetration_m, 0.0);
}

}  // namespace
}  // namespace bead::engine
