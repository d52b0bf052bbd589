#include "engine/therapy/human_input.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <thread>

namespace bead::engine {
namespace {

TEST(HumanInput, TheLastWriteIsReadWithItsTick) {
  HumanInput input;
  HumanInput::Reading r;
  input.read(r);
  EXPECT_FALSE(r.written);
  EXPECT_TRUE(input.write(Eigen::Vector3d(1, -2, 3), 7, 40));
  input.read(r);
  EXPECT_TRUE(r.written);
  EXPECT_EQ(r.force_n, Eigen::Vector3d(1, -2, 3));
  EXPECT_EQ(r.seq, 7);
  EXPECT_EQ(r.at_tick, 40u);
}

TEST(HumanInput, ConnectionsAreCountedAndNoneConnectedIsNotConnected) {
  HumanInput input;
  EXPECT_FALSE(input.connected());
  input.connect();
  EXPECT_TRUE(input.connected());
  input.connect();  // a second screen took over before the first had gone
  input.disconnect();
  EXPECT_TRUE(input.connected());
  input.disconnect();
  EXPECT_FALSE(input.connected());
  EXPECT_EQ(input.connects(), 2u);
  EXPECT_EQ(input.disconnects(), 2u);
}

// A reader racing a writer never sees a force made of two writes.
TEST(HumanInput, AReadRacingAWriteIsNeverTorn) {
  HumanInput input;
  std::atomic<bool> stop{false};
  std::thread writer([&] {
    for (std::uint64_t i = 1; !stop.load(); ++i) {
      const double v = static_cast<double>(i);
      input.write(Eigen::Vector3d(v, v, v), static_cast<std::int64_t>(i), i);
    }
  });
  HumanInput::Reading r;
  for (int n = 0; n < 200'000; ++n) {
    input.read(r);
    if (!r.written) continue;
    ASSERT_EQ(r.force_n.x(), r.force_n.y());
    ASSERT_EQ(r.force_n.y(), r.force_n.z());
    ASSERT_EQ(r.force_n.x(), static_cast<double>(r.at_tick));
    ASSERT_EQ(r.seq, static_cast<std::int64_t>(r.at_tick));
  }
  stop = true;
  writer.join();
}

}  // namespace
}  // namespace bead::engine
