#include "server/json/telemetry_frames.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

TEST(TelemetryFrameBuilder, FiftyFramesPerSecondOfFourSamplesEach) {
  TelemetryFrameBuilder builder;
  std::vector<nlohmann::json> frames;
  for (int i = 0; i < 1000; ++i) {
    engine::Sample s;
    s.t_s = i * 0.001;
    s.hand_position = Eigen::Vector3d(i * 1e-4, 0, 0);
    s.hand_velocity = Eigen::Vector3d(0.1, 0, 0);
    if (builder.add(s)) frames.push_back(nlohmann::json::parse(builder.take()));
  }
  frames.push_back(nlohmann::json::parse(builder.take()));
  ASSERT_EQ(frames.size(), 50u);
  double last_t = -1.0;
  for (const auto& f : frames) {
    EXPECT_EQ(f["type"], "telemetry");
    ASSERT_EQ(f["t_s"].size(), 4u);
    EXPECT_EQ(f["hand"].size(), 4u);
    EXPECT_EQ(f["bead"].size(), 4u);
    EXPECT_EQ(f["speed_m_per_s"].size(), 4u);
    EXPECT_GT(f["t_s"][0].get<double>(), last_t);
    last_t = f["t_s"][3].get<double>();
    EXPECT_NEAR(f["speed_m_per_s"][0].get<double>(), 0.1, 1e-12);
  }
  EXPECT_TRUE(builder.empty());
}

}  // namespace
}  // namespace bead::server
