#include "server/auth/token_authenticator.hpp"

#include <gtest/gtest.h>

#include "tests/unit/db/test_support.hpp"

namespace bead::server {
namespace {

Request request(http::verb verb) {
  Request r{verb, "/api/patients", 11};
  return r;
}

TEST(CookieValue, FindsTheNamedCookieAmongOthersAndHeaders) {
  auto r = request(http::verb::get);
  r.insert(http::field::cookie, "a=1; bead_token=abc ;c=3");
  EXPECT_EQ(cookie_value(r, "bead_token"), "abc");
  EXPECT_EQ(cookie_value(r, "c"), "3");
  EXPECT_FALSE(cookie_value(r, "bead").has_value());
  auto two = request(http::verb::get);
  two.insert(http::field::cookie, "x=1");
  two.insert(http::field::cookie, "bead_token=def");
  EXPECT_EQ(cookie_value(two, "bead_token"), "def");
}

TEST(PresentedToken, BearerFirstThenTheCookie) {
  auto r = request(http::verb::get);
  r.set(http::field::authorization, "bearer  tok1");
  r.insert(http::field::cookie, "bead_token=tok2");
  auto t = presented_token(r);
  ASSERT_TRUE(t.ok());
  EXPECT_EQ((*t)->token, "tok1");
  EXPECT_FALSE((*t)->from_cookie);
  r.erase(http::field::authorization);
  EXPECT_TRUE((*presented_token(r))->from_cookie);
  r.set(http::field::authorization, "Basic YTpi");
  EXPECT_EQ(presented_token(r).error().code, "unauthorized");
  EXPECT_FALSE(presented_token(request(http::verb::get))->has_value());
}

class TokenAuthenticatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    AuthConfig config;
    config.db_path = (dir_.path() / "bead.db").string();
    auth_ = std::move(*AuthService::open(config));
    ASSERT_TRUE(auth_->create_user("ann", "therapist", "a long enough password").ok());
    int retry = 0;
    auto grant = auth_->login("ann", "a long enough password", "127.0.0.1", retry);
    ASSERT_TRUE(grant.ok());
    token_ = grant->issued.token;
    csrf_ = grant->csrf_token;
  }
  db::testing::TempDir dir_;
  std::unique_ptr<AuthService> auth_;
  std::string token_;
  std::string csrf_;
};

TEST_F(TokenAuthenticatorTest, CookieChangesNeedTheCsrfTokenBearerOnesDoNot) {
  TokenAuthenticator authenticator(*auth_);
  auto get = request(http::verb::get);
  get.insert(http::field::cookie, "bead_token=" + token_);
  auto by_cookie = authenticator.authenticate(get);
  ASSERT_TRUE(by_cookie.ok()) << by_cookie.error().code << ": " << by_cookie.error().message;
  EXPECT_EQ(by_cookie->user, "ann");

  auto post = request(http::verb::post);
  post.insert(http::field::cookie, "bead_token=" + token_);
  auto refused = authenticator.authenticate(post);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "forbidden");
  EXPECT_EQ(refused.error().field, "X-CSRF-Token");
  std::string wrong = csrf_;
  wrong.back() = wrong.back() == '0' ? '1' : '0';  // one hex digit off
  post.set(kCsrfHeader, wrong);
  EXPECT_EQ(authenticator.authenticate(post).error().code, "forbidden");
  post.set(kCsrfHeader, csrf_);
  auto with_csrf = authenticator.authenticate(post);
  EXPECT_TRUE(with_csrf.ok()) << with_csrf.error().message;

  auto bearer = request(http::verb::post);
  bearer.set(http::field::authorization, "Bearer " + token_);
  EXPECT_TRUE(authenticator.authenticate(bearer).ok());
}

TEST_F(TokenAuthenticatorTest, NoOrAWrongTokenIsUnauthorized) {
  TokenAuthenticator authenticator(*auth_);
  EXPECT_EQ(authenticator.authenticate(request(http::verb::get)).error().code, "unauthorized");
  auto wrong = request(http::verb::get);
  wrong.set(http::field::authorization, "Bearer " + std::string(64, 'a'));
  EXPECT_EQ(authenticator.authenticate(wrong).error().code, "unauthorized");
}

}  // namespace
}  // namespace bead::server
