#include "engine/device/workspace.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <numbers>

namespace bead::engine {
namespace {

// The column axis stands radial_centre_m() (0.46 m) in front of the workspace centre; rotation 0
// points from it toward the patient (-x), positive toward +y.
TEST(Workspace, CylinderCoordinatesAreMeasuredFromTheColumnAxis) {
  const RobotConfig robot;
  const CylinderCoordinates centre = to_cylinder(robot, Eigen::Vector3d::Zero());
  EXPECT_DOUBLE_EQ(centre.radius_m, 0.46);
  EXPECT_DOUBLE_EQ(centre.rotation_rad, 0.0);
  const CylinderCoordinates c = to_cylinder(robot, Eigen::Vector3d(0.46, 0.3, 0.1));
  EXPECT_DOUBLE_EQ(c.radius_m, 0.3);
  EXPECT_DOUBLE_EQ(c.rotation_rad, std::numbers::pi / 2);
  EXPECT_DOUBLE_EQ(c.height_m, 0.1);
}

TEST(Workspace, APointInsideHasNoViolation) {
  EXPECT_EQ(workspace_violation(RobotConfig{}, Eigen::Vector3d(0.1, 0.05, -0.1)), "");
}

TEST(Workspace, EachLimitIsNamed) {
  const RobotConfig robot;
  EXPECT_NE(workspace_violation(robot, Eigen::Vector3d(0.3, 0, 0)).find("column axis"),
            std::string::npos);
  EXPECT_NE(workspace_violation(robot, Eigen::Vector3d(0, 0.3, 0)).find("the robot to turn"),
            std::string::npos);
  EXPECT_NE(workspace_violation(robot, Eigen::Vector3d(0, 0, 0.25)).find("above the centre"),
            std::string::npos);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(workspace_violation(robot, Eigen::Vector3d(nan, 0, 0)), "is not a finite point");
}

TEST(Workspace, TheMarginShrinksTheWorkspace) {
  const RobotConfig robot;
  const Eigen::Vector3d near_the_top(0.0, 0.0, 0.195);
  EXPECT_EQ(workspace_violation(robot, near_the_top), "");
  EXPECT_NE(workspace_violation(robot, near_the_top, 0.01), "");
}

}  // namespace
}  // namespace bead::engine
