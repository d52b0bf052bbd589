#include "server/auth/display_registry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <set>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace bead::server {
namespace {

using namespace std::chrono_literals;
using Clock = DisplayRegistry::Clock;

// A wall clock the test moves by hand.
struct FakeClock {
  Clock::time_point now = Clock::time_point{} + std::chrono::hours(24 * 365 * 56);
  DisplayConfig config() {
    DisplayConfig c;
    c.clock = [this] { return now; };
    return c;
  }
};

bool is_hex(const std::string& text) {
  return std::all_of(text.begin(), text.end(),
                     [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); });
}

TEST(DisplayRegistry, IssuesATokenAndACodeThatNameTheSession) {
  FakeClock clock;
  DisplayRegistry displays(clock.config());
  auto issued = displays.issue(7);
  ASSERT_TRUE(issued.ok()) << issued.error().message;
  EXPECT_EQ(issued->session_id, 7);
  ASSERT_EQ(issued->token.size(), kDisplayTokenPrefix.size() + 64);
  EXPECT_EQ(issued->token.substr(0, kDisplayTokenPrefix.size()), kDisplayTokenPrefix);
  EXPECT_TRUE(is_hex(issued->token.substr(kDisplayTokenPrefix.size())));
  EXPECT_TRUE(DisplayRegistry::is_display_token(issued->token));
  EXPECT_FALSE(DisplayRegistry::is_display_token(std::string(64, 'a')))
      << "a login token is not a display token";
  ASSERT_EQ(issued->code.size(), kDisplayCodeLength);
  for (char c : issued->code)
    EXPECT_NE(kDisplayCodeAlphabet.find(c), std::string_view::npos) << issued->code;
  EXPECT_TRUE(DisplayRegistry::is_code_text(issued->code));
  EXPECT_EQ(issued->id.size(), 16u);
  EXPECT_TRUE(is_hex(issued->id));
  EXPECT_EQ(issued->created_at.size(), 20u) << issued->created_at;  // 2026-12-15T07:10:21Z
  EXPECT_LT(issued->created_at, issued->code_expires_at);
  EXPECT_LT(issued->code_expires_at, issued->expires_at);

  auto who = displays.authenticate(issued->token);
  ASSERT_TRUE(who.has_value());
  EXPECT_EQ(who->id, issued->id);
  EXPECT_EQ(who->session_id, 7);
  EXPECT_TRUE(displays.valid(issued->id));
  EXPECT_FALSE(displays.authenticate(issued->token + "0").has_value());
  EXPECT_FALSE(displays.authenticate("display_" + std::string(64, '0')).has_value());
  EXPECT_FALSE(displays.valid("0123456789abcdef"));

  const Principal p = display_principal(*who);
  EXPECT_EQ(p.role, "display");
  EXPECT_EQ(p.user, "display:" + issued->id);
  EXPECT_EQ(p.user_id, 0);
  EXPECT_EQ(p.display_session_id, 7);
  EXPECT_EQ(p.display_id, issued->id);
}

TEST(DisplayRegistry, CodesUseNoLookAlikesAndAreReadInEitherCase) {
  EXPECT_EQ(kDisplayCodeAlphabet.size(), 31u);
  for (char c : std::string_view("0O1IL"))
    EXPECT_EQ(kDisplayCodeAlphabet.find(c), std::string_view::npos);
  EXPECT_TRUE(DisplayRegistry::is_code_text("abc234"));
  EXPECT_FALSE(DisplayRegistry::is_code_text("ABC23"));
  EXPECT_FALSE(DisplayRegistry::is_code_text("ABC2345"));
  EXPECT_FALSE(DisplayRegistry::is_code_text("ABC0O1"));
  EXPECT_FALSE(DisplayRegistry::is_code_text("ABC 23"));
  EXPECT_EQ(DisplayRegistry::normalise_code("abc234"), "ABC234");
  DisplayRegistry displays;
  std::set<std::string> codes;
  for (int i = 0; i < 50; ++i) {
    auto issued = displays.issue(100 + i);
    ASSERT_TRUE(issued.ok());
    codes.insert(issued->code);
  }
  EXPECT_EQ(codes.size(), 50u) << "codes of live displays are distinct";
}

TEST(DisplayRegistry, ACodeIsExchangedOnceForATokenOfItsOwn) {
  FakeClock clock;
  DisplayRegistry displays(clock.config());
  auto issued = displays.issue(3);
  ASSERT_TRUE(issued.ok());
  clock.now += 90s;
  std::string lower = issued->code;
  for (char& c : lower) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  auto exchanged = displays.exchange(lower);
  ASSERT_TRUE(exchanged.has_value());
  EXPECT_EQ(exchanged->id, issued->id);
  EXPECT_EQ(exchanged->session_id, 3);
  EXPECT_EQ(exchanged->expires_at, issued->expires_at);
  EXPECT_EQ(exchanged->max_age_s, 12 * 3600 - 90);
  EXPECT_NE(exchanged->token, issued->token);
  EXPECT_TRUE(DisplayRegistry::is_display_token(exchanged->token));
  ASSERT_TRUE(displays.authenticate(exchanged->token).has_value());
  EXPECT_EQ(displays.authenticate(exchanged->token)->id, issued->id);
  EXPECT_TRUE(displays.authenticate(issued->token).has_value()) << "the issued token still works";

  EXPECT_FALSE(displays.exchange(issued->code).has_value()) << "a code is good once";
  EXPECT_FALSE(displays.exchange("ZZZZZZ").has_value());
  const auto listed = displays.list(3);
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_TRUE(listed[0].code_used);
}

TEST(DisplayRegistry, ACodeExpiresAfterTenMinutesTheDisplayAfterTwelveHours) {
  FakeClock clock;
  DisplayRegistry displays(clock.config());
  auto late = displays.issue(1);
  auto in_time = displays.issue(1);
  ASSERT_TRUE(late.ok() && in_time.ok());
  clock.now += 10min - 1s;
  EXPECT_TRUE(displays.exchange(in_time->code).has_value());
  clock.now += 1s;
  EXPECT_FALSE(displays.exchange(late->code).has_value()) << "a code is good for 10 minutes";
  EXPECT_TRUE(displays.authenticate(late->token).has_value())
      << "the display itself goes on after its code expired";

  clock.now = clock.now - 10min + 12h - 1s;
  EXPECT_TRUE(displays.valid(late->id));
  const auto generation = displays.generation();
  clock.now += 1s;
  EXPECT_FALSE(displays.valid(late->id)) << "a display ends 12 h after it was issued";
  EXPECT_FALSE(displays.authenticate(late->token).has_value());
  EXPECT_FALSE(displays.valid(in_time->id));
  EXPECT_EQ(displays.generation(), generation) << "expiry by time is seen by valid() only";
  auto listed = displays.list(1);
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_FALSE(listed[0].active);
  // A later issue forgets what has expired.
  ASSERT_TRUE(displays.issue(2).ok());
  EXPECT_TRUE(displays.list(1).empty());
}

TEST(DisplayRegistry, ARevokedDisplayAuthenticatesNothingAndIsToldOfOnce) {
  FakeClock clock;
  DisplayRegistry displays(clock.config());
  std::vector<std::pair<std::string, std::int64_t>> told;
  displays.set_end_listener(
      [&](const std::string& id, std::int64_t session) { told.emplace_back(id, session); });
  auto kept = displays.issue(5);
  auto revoked = displays.issue(5);
  ASSERT_TRUE(kept.ok() && revoked.ok());
  auto exchanged = displays.exchange(revoked->code);
  ASSERT_TRUE(exchanged.has_value());
  const auto generation = displays.generation();

  EXPECT_EQ(displays.revoke(6, revoked->id).error().code, engine::ErrorCode::not_found)
      << "only through its own session";
  auto done = displays.revoke(5, revoked->id);
  ASSERT_TRUE(done.ok()) << done.error().message;
  EXPECT_TRUE(done->revoked);
  EXPECT_FALSE(done->active);
  EXPECT_FALSE(displays.authenticate(revoked->token).has_value());
  EXPECT_FALSE(displays.authenticate(exchanged->token).has_value());
  EXPECT_FALSE(displays.valid(revoked->id));
  EXPECT_NE(displays.generation(), generation);
  ASSERT_EQ(told.size(), 1u);
  EXPECT_EQ(told[0], std::make_pair(revoked->id, std::int64_t{5}));
  EXPECT_TRUE(displays.authenticate(kept->token).has_value()) << "the other display goes on";

  auto again = displays.revoke(5, revoked->id);
  ASSERT_TRUE(again.ok());
  EXPECT_TRUE(again->revoked);
  EXPECT_EQ(told.size(), 1u) << "revoking again tells nobody";

  auto unknown = displays.revoke(5, "nope");
  ASSERT_FALSE(unknown.ok());
  EXPECT_EQ(unknown.error().code, engine::ErrorCode::not_found);
  EXPECT_EQ(unknown.error().field, "display_id");
  EXPECT_NE(unknown.error().message.find("'nope'"), std::string::npos) << unknown.error().message;
  auto long_id = displays.revoke(5, std::string(200, 'x'));
  EXPECT_LT(long_id.error().message.size(), 120u) << "a long id is quoted in short";

  auto code_of_revoked = displays.issue(5);
  ASSERT_TRUE(code_of_revoked.ok());
  ASSERT_TRUE(displays.revoke(5, code_of_revoked->id).ok());
  EXPECT_FALSE(displays.exchange(code_of_revoked->code).has_value())
      << "a revoked display's code is nothing";
}

TEST(DisplayRegistry, TheSessionsEndEndsEveryDisplayOfIt) {
  DisplayRegistry displays;
  int told = 0;
  displays.set_end_listener([&](const std::string&, std::int64_t session) {
    EXPECT_EQ(session, 8);
    ++told;
  });
  auto a = displays.issue(8);
  auto b = displays.issue(8);
  auto other = displays.issue(9);
  ASSERT_TRUE(a.ok() && b.ok() && other.ok());
  ASSERT_TRUE(displays.revoke(8, b->id).ok());
  EXPECT_EQ(told, 1);
  const auto generation = displays.generation();
  displays.end_session(8);
  EXPECT_EQ(told, 2) << "told of the one that was still usable";
  EXPECT_NE(displays.generation(), generation);
  EXPECT_FALSE(displays.authenticate(a->token).has_value());
  EXPECT_FALSE(displays.valid(a->id));
  EXPECT_FALSE(displays.exchange(a->code).has_value());
  EXPECT_TRUE(displays.valid(other->id));
  for (const auto& d : displays.list(8)) EXPECT_FALSE(d.active);
  displays.end_session(8);
  displays.end_session(12345);  // no displays: nothing happens
  EXPECT_EQ(told, 2);
  EXPECT_EQ(displays.list(8).size(), 2u) << "the list keeps ended displays";
}

TEST(DisplayRegistry, AtMostFourUsableDisplaysPerSession) {
  DisplayRegistry displays;
  std::vector<IssuedDisplay> issued;
  for (int i = 0; i < 4; ++i) {
    auto d = displays.issue(2);
    ASSERT_TRUE(d.ok()) << i;
    issued.push_back(*d);
  }
  auto fifth = displays.issue(2);
  ASSERT_FALSE(fifth.ok());
  EXPECT_EQ(fifth.error().code, engine::ErrorCode::conflict);
  EXPECT_TRUE(displays.issue(3).ok()) << "another session has its own four";
  ASSERT_TRUE(displays.revoke(2, issued[1].id).ok());
  EXPECT_TRUE(displays.issue(2).ok()) << "a revoked display makes room";
  EXPECT_FALSE(displays.issue(2).ok());

  const auto listed = displays.list(2);
  ASSERT_EQ(listed.size(), 5u);
  EXPECT_EQ(listed[0].id, issued[0].id) << "in the order issued";
  EXPECT_TRUE(listed[1].revoked);
  EXPECT_EQ(std::count_if(listed.begin(), listed.end(), [](auto& d) { return d.active; }), 4);
}

TEST(DisplayRegistry, TheListKeepsAFewEndedDisplaysOnly) {
  DisplayConfig config;
  config.ended_kept_per_session = 2;
  DisplayRegistry displays(config);
  std::vector<std::string> ids;
  for (int i = 0; i < 6; ++i) {
    auto d = displays.issue(4);
    ASSERT_TRUE(d.ok());
    ids.push_back(d->id);
    ASSERT_TRUE(displays.revoke(4, d->id).ok());
  }
  ASSERT_TRUE(displays.issue(4).ok());  // prunes
  const auto listed = displays.list(4);
  ASSERT_EQ(listed.size(), 3u);
  EXPECT_EQ(listed[0].id, ids[4]) << "the newest ended ones are kept";
  EXPECT_EQ(listed[1].id, ids[5]);
  EXPECT_TRUE(listed[2].active);
}

TEST(DisplayRegistry, ConnectionsShowAsConnected) {
  DisplayRegistry displays;
  auto d = displays.issue(1);
  ASSERT_TRUE(d.ok());
  EXPECT_FALSE(displays.list(1)[0].connected);
  displays.connection_opened(d->id);
  displays.connection_opened(d->id);
  displays.connection_closed(d->id);
  EXPECT_TRUE(displays.list(1)[0].connected);
  displays.connection_closed(d->id);
  displays.connection_closed(d->id);  // never below none
  EXPECT_FALSE(displays.list(1)[0].connected);
  displays.connection_opened("unknown");  // ignored
}

TEST(DisplayRegistry, IsSafeToUseFromManyThreads) {
  DisplayRegistry displays;
  std::atomic<int> authenticated{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t) {
    threads.emplace_back([&, t] {
      for (int i = 0; i < 200; ++i) {
        const std::int64_t session = t * 1000 + i;
        auto d = displays.issue(session);
        if (!d.ok()) continue;
        if (displays.authenticate(d->token)) ++authenticated;
        (void)displays.exchange(d->code);
        (void)displays.list(session);
        if (i % 2 == 0)
          (void)displays.revoke(session, d->id);
        else
          displays.end_session(session);
        (void)displays.valid(d->id);
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_EQ(authenticated.load(), 800);
}

}  // namespace
}  // namespace bead::server
