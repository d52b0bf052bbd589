#include "server/api/access_policy.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

TEST(AccessPolicy, DecidesFromTheRoutePattern) {
  EXPECT_EQ(access_for("/healthz"), RouteAccess::open);
  EXPECT_EQ(access_for("/api/auth/login"), RouteAccess::open);
  EXPECT_EQ(access_for("/api/auth/logout"), RouteAccess::any_user);
  EXPECT_EQ(access_for("/api/patients"), RouteAccess::any_user);
  EXPECT_EQ(access_for("/api/patients/{id}"), RouteAccess::patient);
  EXPECT_EQ(access_for("/api/patients/{id}/report"), RouteAccess::patient);
  EXPECT_EQ(access_for("/api/sessions"), RouteAccess::any_user);
  EXPECT_EQ(access_for("/api/sessions/{id}/export"), RouteAccess::session);
  EXPECT_EQ(access_for("/api/users"), RouteAccess::admin);
  EXPECT_EQ(access_for("/api/users/{username}/disable"), RouteAccess::admin);
  EXPECT_EQ(access_for("/api/audit"), RouteAccess::admin);
  EXPECT_EQ(access_for("/api/usersx"), RouteAccess::any_user) << "a prefix is not a parent";
  EXPECT_EQ(access_for("/apix"), RouteAccess::open);
}

}  // namespace
}  // namespace bead::server
