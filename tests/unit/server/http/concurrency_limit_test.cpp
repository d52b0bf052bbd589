#include "server/http/concurrency_limit.hpp"

#include <gtest/gtest.h>

#include <optional>

namespace bead::server {
namespace {

TEST(ConcurrencyLimit, GivesAtMostMaxSlotsAndTakesThemBack) {
  auto limit = std::make_shared<ConcurrencyLimit>(2);
  std::optional<ConcurrencyLimit::Slot> a, b;
  a.emplace(limit);
  b.emplace(limit);
  EXPECT_TRUE(a->taken());
  EXPECT_TRUE(b->taken());
  {
    const ConcurrencyLimit::Slot c(limit);
    EXPECT_FALSE(c.taken());
    EXPECT_EQ(limit->in_use(), 2) << "a refused slot holds nothing";
  }
  a.reset();
  const ConcurrencyLimit::Slot d(limit);
  EXPECT_TRUE(d.taken());
}

TEST(ConcurrencyLimit, ZeroRefusesEverything) {
  auto limit = std::make_shared<ConcurrencyLimit>(0);
  const ConcurrencyLimit::Slot slot(limit);
  EXPECT_FALSE(slot.taken());
  EXPECT_EQ(limit->in_use(), 0);
}

}  // namespace
}  // namespace bead::server
