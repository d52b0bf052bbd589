#include "server/auth/token_cache.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

using namespace std::chrono_literals;
const Principal kAnn{"ann", "therapist", 2, ""};
const Principal kBob{"bob", "therapist", 3, ""};

TEST(TokenCache, RemembersAValidTokenForItsTtlOnly) {
  TokenCache cache(1000ms);
  const auto t0 = TokenCache::Clock::now();
  EXPECT_FALSE(cache.find("tok", t0));
  cache.put("tok", kAnn, cache.generation(), t0);
  ASSERT_TRUE(cache.find("tok", t0 + 999ms));
  EXPECT_EQ(cache.find("tok", t0 + 999ms)->user, "ann");
  EXPECT_FALSE(cache.find("tok", t0 + 1000ms));
}

TEST(TokenCache, ForStoppingATokenIsRememberedPastTheTtlUntilItIsForgotten) {
  TokenCache cache(1000ms);
  const auto t0 = TokenCache::Clock::now();
  cache.put("tok", kAnn, cache.generation(), t0);
  EXPECT_FALSE(cache.find("tok", t0 + 5s)) << "an ordinary request asks the database again";
  ASSERT_TRUE(cache.find_recent("tok", t0 + 5s, 1800s));
  EXPECT_EQ(cache.find_recent("tok", t0 + 5s, 1800s)->user, "ann");
  EXPECT_FALSE(cache.find_recent("tok", t0 + 1800s, 1800s)) << "not past the idle time";
  cache.forget_user("ann");
  EXPECT_FALSE(cache.find_recent("tok", t0 + 5s, 1800s)) << "nor once revoked";
}

TEST(TokenCache, LogoutAndUserRevocationForgetAtOnce) {
  TokenCache cache(1000ms);
  const auto t0 = TokenCache::Clock::now();
  cache.put("a1", kAnn, cache.generation(), t0);
  cache.put("a2", kAnn, cache.generation(), t0);
  cache.put("b1", kBob, cache.generation(), t0);
  cache.forget_token("a1");
  EXPECT_FALSE(cache.find("a1", t0));
  EXPECT_TRUE(cache.find("a2", t0));
  cache.forget_user("ann");
  EXPECT_FALSE(cache.find("a2", t0));
  EXPECT_TRUE(cache.find("b1", t0));
}

TEST(TokenCache, ACheckThatRacedARevocationIsNotRemembered) {
  TokenCache cache(1000ms);
  const auto t0 = TokenCache::Clock::now();
  const auto generation = cache.generation();  // the database check begins
  cache.forget_user("ann");                    // a password change meanwhile
  cache.put("a1", kAnn, generation, t0);       // the check's (stale) success
  EXPECT_FALSE(cache.find("a1", t0));
}

TEST(TokenCache, ZeroTtlRemembersNothing) {
  TokenCache cache(0ms);
  const auto t0 = TokenCache::Clock::now();
  cache.put("a1", kAnn, cache.generation(), t0);
  EXPECT_FALSE(cache.find("a1", t0));
}

}  // namespace
}  // namespace bead::server
