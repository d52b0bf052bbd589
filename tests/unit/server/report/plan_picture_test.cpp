#include "server/report/plan_picture.hpp"

#include <gtest/gtest.h>

#include <string>

#include "server/json/plan_json.hpp"

namespace bead::server {
namespace {

using nlohmann::json;

engine::MovementSchedule schedule_of(const std::string& plan) {
  auto loaded = load_plan_json(json::parse(plan), "plan", engine::RobotConfig{});
  EXPECT_TRUE(loaded.ok()) << (loaded.ok() ? "" : loaded.error().message);
  return loaded.ok() ? loaded->schedule : engine::MovementSchedule{};
}

std::size_t count(const std::string& text, const std::string& part) {
  std::size_t n = 0;
  for (std::size_t at = text.find(part); at != std::string::npos; at = text.find(part, at + 1)) ++n;
  return n;
}

// The paths the picture draws in each view: one per movement, or each a fork offers.
std::size_t paths_of(const engine::MovementSchedule& s) {
  std::size_t n = 0;
  for (const auto& m : s.movements) n += m.offered_paths.empty() ? 1 : m.offered_paths.size();
  return n;
}

constexpr const char* kReach = R"({"exercises": [{"kind": "point_to_point",
    "targets": [[0.1, 0.05, 0.0], [0.0, -0.08, 0.06]], "return_to_start": true}]})";

TEST(PlanPicture, HasAnEscapedTitleAndTwoViews) {
  const std::string svg = plan_picture_svg(schedule_of(kReach), nullptr, "Reach <far> & \"back\"");
  EXPECT_EQ(svg.rfind("<svg xmlns=\"http://www.w3.org/2000/svg\"", 0), 0u) << svg;
  EXPECT_EQ(svg.substr(svg.size() - 6), "</svg>");
  EXPECT_NE(svg.find("role=\"img\""), std::string::npos);
  EXPECT_NE(svg.find("<title>Reach &lt;far&gt; &amp; &quot;back&quot;</title>"), std::string::npos)
      << svg;
  EXPECT_EQ(svg.find("<far>"), std::string::npos);
  EXPECT_EQ(count(svg, "<title>"), 1u);
  // Two views, each a group with its frame and its label.
  EXPECT_EQ(count(svg, "<g>"), 2u);
  EXPECT_EQ(count(svg, "</g>"), 2u);
  EXPECT_EQ(count(svg, "<rect "), 2u);
  EXPECT_NE(svg.find(">from above</text>"), std::string::npos);
  EXPECT_NE(svg.find(">from the side</text>"), std::string::npos);
  EXPECT_LT(svg.find("from above"), svg.find("from the side"));
}

TEST(PlanPicture, DrawsAPolylinePerMovementPathInEachView) {
  const engine::MovementSchedule reach = schedule_of(kReach);
  ASSERT_FALSE(reach.movements.empty());
  const std::string svg = plan_picture_svg(reach, nullptr, "Reach");
  EXPECT_EQ(count(svg, "<polyline "), 2 * paths_of(reach));
  EXPECT_GE(count(svg, "<polyline "), 2u * 3u);  // out, across, and back at least
  // The returns are drawn faint, the reaches not.
  std::size_t returns = 0;
  for (const auto& m : reach.movements) returns += m.is_return ? 1 : 0;
  EXPECT_GT(returns, 0u);
  EXPECT_EQ(count(svg, "stroke=\"#b0b8c4\""), 2 * returns);

  // The first target, [0.1, 0.05, 0]: from above at (y, x) -> (70, 40) px; from the side, in the
  // second view 132 px along, at (x, z) -> (212, 60) px.
  EXPECT_NE(svg.find("<circle cx=\"70.0\" cy=\"40.0\" r=\"4\""), std::string::npos) << svg;
  EXPECT_NE(svg.find("<circle cx=\"212.0\" cy=\"60.0\" r=\"4\""), std::string::npos) << svg;

  // A fork draws each path it offers.
  const engine::MovementSchedule fork = schedule_of(R"({"exercises": [{"kind": "fork",
      "mode": "active_assisted", "targets": [[0.1, -0.08, 0], [0.1, 0.08, 0], [0.12, 0, 0.05]]}]})");
  ASSERT_FALSE(fork.movements.empty());
  EXPECT_EQ(fork.movements[0].offered_paths.size(), 3u);
  const std::string forked = plan_picture_svg(fork, nullptr, "Fork");
  EXPECT_EQ(count(forked, "<polyline "), 2 * paths_of(fork));
  EXPECT_GE(count(forked, "<polyline "), 6u);
}

TEST(PlanPicture, DrawsTheReachOnlyWhenOneIsGiven) {
  const engine::MovementSchedule s = schedule_of(kReach);
  EXPECT_EQ(plan_picture_svg(s, nullptr, "Reach").find("class=\"reach\""), std::string::npos);
  engine::ReachWorkspace reach;
  reach.centre = Eigen::Vector3d(0.0, 0.0, 0.0);
  reach.semi_axes_m = Eigen::Vector3d(0.15, 0.12, 0.06);
  const std::string svg = plan_picture_svg(s, &reach, "Reach");
  EXPECT_EQ(count(svg, "<polygon class=\"reach\""), 2u);  // one in each view
  // Drawn beneath the paths.
  EXPECT_LT(svg.find("class=\"reach\""), svg.find("<polyline"));
  // The top view's outline passes 0.15 m forward of the centre: (60, 30) px.
  EXPECT_NE(svg.find("60.0,30.0 "), std::string::npos) << svg;
  // Otherwise the same picture.
  EXPECT_EQ(count(svg, "<polyline "), count(plan_picture_svg(s, nullptr, "Reach"), "<polyline "));
}

}  // namespace
}  // namespace bead::server
