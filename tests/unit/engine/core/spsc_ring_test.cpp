#include "engine/core/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace bead::engine {
namespace {

TEST(SpscRing, PushFailsWhenFullAndPopsInOrder) {
  SpscRing<int, 4> ring;
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(ring.push(i));
  EXPECT_FALSE(ring.push(99));
  int v = -1;
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_FALSE(ring.pop(v));
}

TEST(SpscRing, TransfersEveryItemBetweenThreadsInOrder) {
  SpscRing<std::uint64_t, 1024> ring;
  constexpr std::uint64_t kCount = 2'000'000;
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kCount;)
      if (ring.push(i)) ++i;
  });
  std::uint64_t expected = 0, v = 0;
  while (expected < kCount) {
    if (ring.pop(v)) {
      ASSERT_EQ(v, expected);
      ++expected;
    }
  }
  producer.join();
  EXPECT_EQ(ring.size_approx(), 0u);
}

}  // namespace
}  // namespace bead::engine
