// A patient screen's token through the accounts: AuthService checks it in the display registry,
// exchanges a code (throttled per address, audited), and the TokenAuthenticator takes it as
// Bearer or from the bead_display cookie.
#include <gtest/gtest.h>

#include <memory>
#include <string>

#include "server/auth/auth_service.hpp"
#include "server/auth/token_authenticator.hpp"
#include "tests/unit/db/test_support.hpp"

namespace bead::server {
namespace {

constexpr const char* kPassword = "a long enough password";

class DisplayAuthTest : public ::testing::Test {
 protected:
  void SetUp() override {
    AuthConfig config;
    config.db_path = (dir_.path() / "bead.db").string();
    config.throttle.max_failures_per_address = 3;
    auto made = AuthService::open(config);
    ASSERT_TRUE(made.ok()) << made.error().message;
    auth_ = std::move(*made);
    ASSERT_TRUE(auth_->create_user("ann", "therapist", kPassword).ok());
    int retry = 0;
    auto grant = auth_->login("ann", kPassword, "127.0.0.1", retry);
    ASSERT_TRUE(grant.ok());
    login_token_ = grant->issued.token;
  }
  engine::Result<ExchangedDisplay> exchange(const std::string& code,
                                            const std::string& address = "10.0.0.9",
                                            bool session_open = true) {
    int retry = 0;
    return auth_->exchange_display_code(
        code, address, [session_open](std::int64_t) { return session_open; }, retry);
  }
  db::testing::TempDir dir_;
  std::unique_ptr<AuthService> auth_;
  std::string login_token_;
};

TEST_F(DisplayAuthTest, ADisplayTokenAuthenticatesAsThePatientScreenOfItsSession) {
  auto issued = auth_->displays().issue(11);
  ASSERT_TRUE(issued.ok());
  auto who = auth_->authenticate(issued->token);
  ASSERT_TRUE(who.ok()) << who.error().message;
  EXPECT_EQ(who->role, "display");
  EXPECT_EQ(who->user, "display:" + issued->id);
  EXPECT_EQ(who->user_id, 0);
  EXPECT_EQ(who->display_session_id, 11);
  EXPECT_EQ(who->display_id, issued->id);
  auto remembered =
      auth_->authenticate_from_memory(issued->token, Authenticator::Recency::for_stopping);
  ASSERT_TRUE(remembered.has_value());
  EXPECT_EQ(remembered->display_id, issued->id);

  auto login = auth_->authenticate(login_token_);
  ASSERT_TRUE(login.ok());
  EXPECT_TRUE(login->display_id.empty()) << "a login is no patient screen";
  EXPECT_EQ(login->display_session_id, 0);

  ASSERT_TRUE(auth_->displays().revoke(11, issued->id).ok());
  EXPECT_EQ(auth_->authenticate(issued->token).error().code, engine::ErrorCode::unauthorized);
  EXPECT_FALSE(
      auth_->authenticate_from_memory(issued->token, Authenticator::Recency::current).has_value());
}

TEST_F(DisplayAuthTest, ACodeIsExchangedOnceAndEveryExchangeIsAudited) {
  auto issued = auth_->displays().issue(12);
  ASSERT_TRUE(issued.ok());
  auto exchanged = exchange(issued->code, "10.0.0.4");
  ASSERT_TRUE(exchanged.ok()) << exchanged.error().message;
  EXPECT_EQ(exchanged->id, issued->id);
  EXPECT_EQ(exchanged->session_id, 12);
  auto who = auth_->authenticate(exchanged->token);
  ASSERT_TRUE(who.ok());
  EXPECT_EQ(who->display_id, issued->id);

  auto again = exchange(issued->code, "10.0.0.4");
  ASSERT_FALSE(again.ok());
  EXPECT_EQ(again.error().code, engine::ErrorCode::not_found);
  EXPECT_EQ(again.error().field, "code");

  auto entries = auth_->list_audit(10, std::nullopt);
  ASSERT_TRUE(entries.ok()) << entries.error().message;
  ASSERT_GE(entries->size(), 2u);
  EXPECT_EQ((*entries)[0].action, "display_exchange_failed");
  EXPECT_EQ((*entries)[0].resource, "/api/displays/exchange");
  EXPECT_EQ((*entries)[0].status, 404);
  EXPECT_EQ((*entries)[0].remote_address, "10.0.0.4");
  EXPECT_EQ((*entries)[1].action, "display_exchange");
  EXPECT_EQ((*entries)[1].resource, "/api/sessions/12/displays/" + issued->id);
  EXPECT_EQ((*entries)[1].username, "display:" + issued->id);
  EXPECT_FALSE((*entries)[1].user_id.has_value());
  EXPECT_EQ((*entries)[1].status, 200);
}

TEST_F(DisplayAuthTest, ADisplayWhoseSessionHasEndedIsNotExchanged) {
  auto issued = auth_->displays().issue(13);
  ASSERT_TRUE(issued.ok());
  auto refused = exchange(issued->code, "10.0.0.5", false);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, engine::ErrorCode::not_found)
      << "the same answer as a wrong code";
  EXPECT_EQ(refused.error().field, "code");
  EXPECT_FALSE(auth_->displays().valid(issued->id)) << "the session's displays have ended";
  EXPECT_FALSE(auth_->authenticate(issued->token).ok());
}

TEST_F(DisplayAuthTest, WrongCodesAreThrottledPerAddress) {
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(exchange("ZZZZZZ", "10.0.0.1").error().code, engine::ErrorCode::not_found);
  auto issued = auth_->displays().issue(14);
  ASSERT_TRUE(issued.ok());
  int retry = 0;
  auto throttled = auth_->exchange_display_code(
      issued->code, "10.0.0.1", [](std::int64_t) { return true; }, retry);
  ASSERT_FALSE(throttled.ok());
  EXPECT_EQ(throttled.error().code, engine::ErrorCode::too_many_requests);
  EXPECT_GT(retry, 0);
  EXPECT_TRUE(exchange(issued->code, "10.0.0.2").ok())
      << "another address is not throttled, and the throttled attempt left the code unused";
  // Logins from the throttled address are counted apart.
  int login_retry = 0;
  EXPECT_TRUE(auth_->login("ann", kPassword, "10.0.0.1", login_retry).ok());
}

Request display_request(http::verb verb, std::string target) {
  Request r{verb, target, 11};
  return r;
}

TEST_F(DisplayAuthTest, TheAuthenticatorTakesTheDisplayCookieOrBearer) {
  TokenAuthenticator authenticator(*auth_);
  auto issued = auth_->displays().issue(15);
  ASSERT_TRUE(issued.ok());

  auto by_cookie = display_request(http::verb::get, "/api/sessions/15/display");
  by_cookie.insert(http::field::cookie, "bead_display=" + issued->token);
  auto who = authenticator.authenticate(by_cookie);
  ASSERT_TRUE(who.ok()) << who.error().message;
  EXPECT_EQ(who->display_id, issued->id);
  EXPECT_FALSE(who->token_id.empty());

  auto bearer = display_request(http::verb::get, "/api/patients");
  bearer.set(http::field::authorization, "Bearer " + issued->token);
  ASSERT_TRUE(authenticator.authenticate(bearer).ok());
  EXPECT_EQ(authenticator.authenticate(bearer)->role, "display");

  auto from_memory =
      authenticator.authenticate_from_memory(by_cookie, Authenticator::Recency::for_stopping);
  ASSERT_TRUE(from_memory.has_value());
  ASSERT_TRUE(from_memory->ok());
  EXPECT_EQ((*from_memory)->display_id, issued->id);

  // No CSRF token for a patient screen's cookie (it may change nothing: the access policy).
  auto post = display_request(http::verb::post, "/api/sessions/15/stop");
  post.insert(http::field::cookie, "bead_display=" + issued->token);
  auto posted = authenticator.authenticate(post);
  ASSERT_TRUE(posted.ok()) << posted.error().message;
  EXPECT_EQ(posted->role, "display");

  // Both cookies: the display's on its own endpoints, the login's elsewhere.
  const std::string both = "bead_token=" + login_token_ + "; bead_display=" + issued->token;
  for (const char* target :
       {"/api/sessions/15/display", "/api/sessions/15/display?x=1", "/ws/sessions/15/patient"}) {
    auto r = display_request(http::verb::get, target);
    r.insert(http::field::cookie, both);
    auto p = authenticator.authenticate(r);
    ASSERT_TRUE(p.ok()) << target;
    EXPECT_EQ(p->role, "display") << target;
  }
  for (const char* target : {"/api/patients", "/ws/sessions/15", "/api/sessions/15/displays",
                             "/api/sessions/15/x/display"}) {
    auto r = display_request(http::verb::get, target);
    r.insert(http::field::cookie, both);
    auto p = authenticator.authenticate(r);
    ASSERT_TRUE(p.ok()) << target;
    EXPECT_EQ(p->user, "ann") << target;
  }

  ASSERT_TRUE(auth_->displays().revoke(15, issued->id).ok());
  auto revoked = authenticator.authenticate(by_cookie);
  ASSERT_FALSE(revoked.ok());
  EXPECT_EQ(revoked.error().code, engine::ErrorCode::unauthorized);
}

TEST(DisplayEndpoint, NamesThePatientScreensOwnEndpointsOnly) {
  EXPECT_TRUE(is_display_endpoint("/api/sessions/3/display"));
  EXPECT_TRUE(is_display_endpoint("/api/sessions/3/display?a=b"));
  EXPECT_TRUE(is_display_endpoint("/ws/sessions/42/patient"));
  EXPECT_FALSE(is_display_endpoint("/api/sessions/3/displays"));
  EXPECT_FALSE(is_display_endpoint("/api/sessions//display"));
  EXPECT_FALSE(is_display_endpoint("/api/sessions/3/4/display"));
  EXPECT_FALSE(is_display_endpoint("/ws/sessions/42"));
  EXPECT_FALSE(is_display_endpoint("/api/patients"));
}

}  // namespace
}  // namespace bead::server
