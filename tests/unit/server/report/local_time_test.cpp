#include "server/report/local_time.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <ctime>
#include <string>

namespace bead::server {
namespace {

// Runs with the process's time zone set to `zone`, then puts the old one back.
class TimeZone {
 public:
  explicit TimeZone(const char* zone) {
    if (const char* old = std::getenv("TZ")) old_ = old;
    had_ = std::getenv("TZ") != nullptr;
    setenv("TZ", zone, 1);
    tzset();
  }
  ~TimeZone() {
    if (had_)
      setenv("TZ", old_.c_str(), 1);
    else
      unsetenv("TZ");
    tzset();
  }

 private:
  std::string old_;
  bool had_ = false;
};

TEST(LocalTime, AStoredUtcTimeIsShownInTheLocalZoneWithItsName) {
  const TimeZone berlin("Europe/Berlin");
  EXPECT_EQ(local_time_text("2026-12-21T21:08:01Z"), "2026-12-21 22:08 CET");
  EXPECT_EQ(local_time_text("2026-07-01T10:00:00Z"), "2026-07-01 12:00 CEST");
  const TimeZone utc("UTC");
  EXPECT_EQ(local_time_text("2026-12-21T21:08:01Z"), "2026-12-21 21:08 UTC");
}

TEST(LocalTime, AnythingElseIsLeftAsItIs) {
  EXPECT_EQ(local_time_text(""), "");
  EXPECT_EQ(local_time_text("yesterday"), "yesterday");
  EXPECT_EQ(local_time_text("2026-12-21T21:08:01"), "2026-12-21T21:08:01");
  EXPECT_EQ(local_time_text("2026-12-21T21:08:01Z trailing"), "2026-12-21T21:08:01Z trailing");
}

}  // namespace
}  // namespace bead::server
