#include "db/clock.hpp"

#include <gtest/gtest.h>

namespace bead::db {
namespace {

TEST(Clock, FormatsUtcIso8601WithZ) {
  using namespace std::chrono;
  const sys_seconds t = sys_days{year{2026} / December / 14} + hours{19} + minutes{30} + seconds{5};
  EXPECT_EQ(format_utc_iso8601(t), "2026-12-14T19:30:05Z");
  EXPECT_EQ(format_utc_iso8601(t + milliseconds{999}), "2026-12-14T19:30:05Z");  // truncated
  EXPECT_EQ(format_utc_iso8601(system_clock::time_point{}), "1970-01-01T00:00:00Z");
}

TEST(Clock, NowHasTheStoredShape) {
  const std::string now = utc_now_iso8601();
  ASSERT_EQ(now.size(), 20u);
  EXPECT_EQ(now[4], '-');
  EXPECT_EQ(now[10], 'T');
  EXPECT_EQ(now[19], 'Z');
  EXPECT_GE(now, "2024-01-01T00:00:00Z");
}

}  // namespace
}  // namespace bead::db
