#include "server/auth/auth_service.hpp"

#include <gtest/gtest.h>

#include <future>
#include <string>
#include <vector>

#include "tests/unit/db/test_support.hpp"

namespace bead::server {
namespace {

using engine::Result;

constexpr const char* kPassword = "a long enough password";

class AuthServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    AuthConfig config;
    config.db_path = (dir_.path() / "bead.db").string();
    config.throttle.max_failures_per_user = 3;
    auto made = AuthService::open(config);
    ASSERT_TRUE(made.ok()) << made.error().message;
    auth_ = std::move(*made);
    ASSERT_TRUE(auth_->create_user("root", "admin", kPassword).ok());
    ASSERT_TRUE(auth_->create_user("ann", "therapist", kPassword).ok());
  }
  Result<LoginGrant> login(const std::string& user, const std::string& password,
                           const std::string& address = "10.0.0.1") {
    int retry = 0;
    return auth_->login(user, password, address, retry);
  }
  db::testing::TempDir dir_;
  std::unique_ptr<AuthService> auth_;
};

TEST_F(AuthServiceTest, ALoginGivesATokenThatAuthenticatesUntilLogout) {
  auto grant = login("ann", kPassword);
  ASSERT_TRUE(grant.ok()) << grant.error().message;
  EXPECT_EQ(grant->issued.token.size(), 64u);
  EXPECT_EQ(grant->csrf_token, csrf_token_for(grant->issued.token));
  EXPECT_NE(grant->csrf_token, grant->issued.token);
  auto who = auth_->authenticate(grant->issued.token);
  ASSERT_TRUE(who.ok());
  EXPECT_EQ(who->user, "ann");
  EXPECT_EQ(who->role, "therapist");
  EXPECT_GT(who->user_id, 0);
  ASSERT_TRUE(auth_->logout(grant->issued.token, *who, "10.0.0.1").ok());
  EXPECT_EQ(auth_->authenticate(grant->issued.token).error().code, "unauthorized");
}

TEST_F(AuthServiceTest, WrongPasswordsAreThrottledPerUserWithARetryTime) {
  for (int i = 0; i < 3; ++i)
    EXPECT_EQ(login("ann", "wrong password!!").error().code, "unauthorized");
  int retry = 0;
  auto refused = auth_->login("ann", kPassword, "10.0.0.2", retry);
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "too_many_requests");
  EXPECT_GT(retry, 250);  // the 5-minute window
  EXPECT_TRUE(login("root", kPassword).ok()) << "other users are not throttled";
}

TEST_F(AuthServiceTest, ConcurrentLoginsBeyondTheVerifierSlotsAreRefusedAtOnce) {
  std::vector<std::future<std::string>> results;
  for (int i = 0; i < 4; ++i) {
    results.push_back(std::async(std::launch::async, [&, i] {
      auto r = login("root", kPassword, "10.0.1." + std::to_string(i));
      return r ? std::string("ok") : std::string(to_string(r.error().code));
    }));
  }
  int ok = 0;
  int busy = 0;
  for (auto& r : results) {
    const auto code = r.get();
    ok += code == "ok";
    busy += code == "too_many_requests";
  }
  EXPECT_GE(ok, 1);
  EXPECT_EQ(ok + busy, 4);
}

TEST_F(AuthServiceTest, ThePasswordChangeChecksTheCurrentOneAndRevokesTokens) {
  auto grant = login("ann", kPassword);
  ASSERT_TRUE(grant.ok());
  const Principal ann = *auth_->authenticate(grant->issued.token);
  int retry = 0;
  auto wrong =
      auth_->change_own_password(ann, "not the password", "a new long password", "10.0.0.1", retry);
  ASSERT_FALSE(wrong.ok());
  EXPECT_EQ(wrong.error().code, "forbidden");
  EXPECT_EQ(wrong.error().field, "current_password");
  ASSERT_TRUE(
      auth_->change_own_password(ann, kPassword, "a new long password", "10.0.0.1", retry).ok());
  EXPECT_FALSE(auth_->authenticate(grant->issued.token).ok());
  EXPECT_TRUE(login("ann", "a new long password").ok());
}

TEST_F(AuthServiceTest, TheLastEnabledAdminCannotBeDisabled) {
  auto refused = auth_->disable_user("root");
  ASSERT_FALSE(refused.ok());
  EXPECT_EQ(refused.error().code, "conflict");
  ASSERT_TRUE(auth_->create_user("root2", "admin", kPassword).ok());
  EXPECT_TRUE(auth_->disable_user("root").ok());
  EXPECT_EQ(login("root", kPassword).error().code, "unauthorized");
  EXPECT_TRUE(auth_->disable_user("ann").ok());
}

TEST_F(AuthServiceTest, LoginsAndFailuresAreAuditedNewestFirst) {
  ASSERT_TRUE(login("ann", kPassword, "10.0.0.7").ok());
  ASSERT_FALSE(login("nobody", kPassword, "10.0.0.8").ok());
  auth_->audit(Principal{"ann", "therapist", 2, ""}, "GET /api/patients/{id}", "/api/patients/1",
               "10.0.0.7", 200);
  auto entries = auth_->list_audit(10, std::nullopt);
  ASSERT_TRUE(entries.ok()) << entries.error().message;
  ASSERT_EQ(entries->size(), 3u);
  EXPECT_EQ((*entries)[0].action, "GET /api/patients/{id}");
  EXPECT_EQ((*entries)[0].status, 200);
  EXPECT_EQ((*entries)[1].action, "login_failed");
  EXPECT_EQ((*entries)[1].username, "nobody");
  EXPECT_FALSE((*entries)[1].user_id.has_value());
  EXPECT_EQ((*entries)[1].remote_address, "10.0.0.8");
  EXPECT_EQ((*entries)[1].status, 401);
  EXPECT_EQ((*entries)[2].action, "login");
  EXPECT_EQ((*entries)[2].resource, "user:ann");
}

}  // namespace
}  // namespace bead::server
