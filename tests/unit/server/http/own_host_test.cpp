#include "server/http/own_host.hpp"

#include <gtest/gtest.h>

namespace bead::server {
namespace {

TEST(OwnHost, IpLiteralsLocalhostAndGivenNamesAreOurs) {
  const std::vector<std::string> names = {"clinic.example"};
  EXPECT_TRUE(host_is_ours("127.0.0.1:8080", names));
  EXPECT_TRUE(host_is_ours("10.1.2.3", names));
  EXPECT_TRUE(host_is_ours("[::1]:8080", names));
  EXPECT_TRUE(host_is_ours("localhost:8080", names));
  EXPECT_TRUE(host_is_ours("Clinic.Example:8443", names));
}

TEST(OwnHost, AnotherSitesNameIsNot) {
  EXPECT_FALSE(host_is_ours("evil.example:8080", {"clinic.example"}));
  EXPECT_FALSE(host_is_ours("", {}));
  EXPECT_FALSE(host_is_ours("[::1", {}));
}

TEST(OwnHost, OriginHost) {
  EXPECT_EQ(origin_host("https://clinic.example:8443"), "clinic.example");
  EXPECT_EQ(origin_host("http://[::1]:8080"), "::1");
  EXPECT_EQ(origin_host("null"), "");
}

}  // namespace
}  // namespace bead::server
