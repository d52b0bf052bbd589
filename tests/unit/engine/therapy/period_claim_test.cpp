#include "engine/therapy/period_claim.hpp"

#include <gtest/gtest.h>

namespace bead::engine {
namespace {

TEST(PeriodClaim, OneHolderAtATime) {
  PeriodClaim claim;
  EXPECT_EQ(claim.last(), -1);
  ASSERT_TRUE(claim.try_acquire());
  EXPECT_FALSE(claim.try_acquire());  // a second worker passes the session by
  claim.set_last(41);
  claim.release();
  ASSERT_TRUE(claim.try_acquire());
  EXPECT_EQ(claim.last(), 41);
  claim.release();
}

}  // namespace
}  // namespace bead::engine
