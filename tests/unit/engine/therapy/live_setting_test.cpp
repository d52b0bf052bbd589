#include "engine/therapy/live_setting.hpp"

#include <gtest/gtest.h>

namespace bead::engine {
namespace {

TEST(LiveSetting, TheTickTakesEachChangeOnceWithWhoAskedForIt) {
  LiveSetting live;
  std::uint64_t seen = 0;
  EXPECT_FALSE(live.take(seen)) << "nothing written yet";
  live.request(0.4, 7);
  auto c = live.take(seen);
  ASSERT_TRUE(c);
  EXPECT_DOUBLE_EQ(c->value, 0.4);
  EXPECT_EQ(c->by_user, 7);
  EXPECT_FALSE(live.take(seen)) << "taken once";
  // The same value asked again is a change of its own; a value out of range is clamped.
  live.request(0.4, 7);
  EXPECT_TRUE(live.take(seen));
  live.request(1.7, 2);
  EXPECT_DOUBLE_EQ(live.take(seen)->value, 1.0);
}

TEST(LiveSetting, EveryRequestIsSeenAcrossTheCountsWrap) {
  LiveSetting live;
  std::uint64_t seen = 0;
  for (int i = 0; i < 600; ++i) {
    live.request(0.5, 3);
    ASSERT_TRUE(live.take(seen)) << "request " << i;
  }
}

}  // namespace
}  // namespace bead::engine
