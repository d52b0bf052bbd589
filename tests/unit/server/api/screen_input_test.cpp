#include "server/api/screen_input.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

TEST(ScreenInput, AFrameGivesItsSeqAndForce) {
  auto frame = parse_screen_frame(R"({"type": "input", "seq": 12, "force_n": [1.5, -2, 0]})");
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_EQ(frame->seq, 12);
  EXPECT_EQ(frame->force_n, Eigen::Vector3d(1.5, -2, 0));
}

TEST(ScreenInput, APingGivesItsSeqAndNoForce) {
  auto frame = parse_screen_frame(R"({"type": "ping", "seq": 3})");
  ASSERT_TRUE(frame.ok()) << frame.error().message;
  EXPECT_TRUE(frame->ping);
  EXPECT_EQ(frame->seq, 3);
  EXPECT_EQ(parse_screen_frame(R"({"type": "ping", "seq": 3, "force_n": [1, 0, 0]})").error().code,
            "unknown_field");
  EXPECT_EQ(parse_screen_frame(R"({"type": "ping"})").error().field, "seq");
}

TEST(ScreenInput, BadFramesNameWhatIsWrong) {
  EXPECT_EQ(parse_screen_frame("{").error().code, "malformed_json");
  EXPECT_EQ(
      parse_screen_frame(R"({"type": "command", "seq": 1, "force_n": [0, 0, 0]})").error().field,
      "type");
  EXPECT_EQ(parse_screen_frame(R"({"type": "input", "force_n": [0, 0, 0]})").error().field, "seq");
  EXPECT_EQ(parse_screen_frame(R"({"type": "input", "seq": 1, "force_n": [0, 0]})").error().field,
            "force_n");
  // Too large to be a number at all (JSON has no NaN or infinity): not a frame.
  const auto infinite =
      parse_screen_frame(R"({"type": "input", "seq": 1, "force_n": [0, 1e999, 0]})");
  ASSERT_FALSE(infinite.ok());
  EXPECT_EQ(infinite.error().code, "malformed_json") << infinite.error().message;
  EXPECT_EQ(
      parse_screen_frame(R"({"type": "input", "seq": 1, "force_n": [0, "x", 0]})").error().field,
      "force_n[1]");
  EXPECT_EQ(parse_screen_frame(R"({"type": "input", "seq": 1, "force_n": [0, 0, 0], "x": 1})")
                .error()
                .code,
            "unknown_field");
  const std::string huge = R"({"type": "input", "seq": 1, "force_n": [0, 0, 0], "pad": ")" +
                           std::string(600, ' ') + "\"}";
  EXPECT_EQ(parse_screen_frame(huge).error().code, "body_too_large");
}

TEST(ScreenInput, TheRateLimitLetsABurstThroughAndThenItsRate) {
  InputRateLimit limit(250.0, 50.0);
  auto t = std::chrono::steady_clock::time_point{} + std::chrono::seconds(100);
  int allowed = 0;
  for (int i = 0; i < 100; ++i) allowed += limit.allow(t);
  EXPECT_EQ(allowed, 50) << "the burst";
  EXPECT_EQ(limit.refused(), 50u);
  // 100 Hz, as a screen sends, for two seconds: every frame.
  allowed = 0;
  for (int i = 0; i < 200; ++i) allowed += limit.allow(t += std::chrono::milliseconds(10));
  EXPECT_EQ(allowed, 200);
  // 1000 Hz for two seconds: about 250 a second.
  allowed = 0;
  for (int i = 0; i < 2000; ++i) allowed += limit.allow(t += std::chrono::milliseconds(1));
  EXPECT_NEAR(allowed, 550, 5);  // the bucket's 50, then 250 a second
}

}  // namespace
}  // namespace bead::server
