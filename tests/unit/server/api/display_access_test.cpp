// The patient screen's routes and what the access policy lets a patient screen do: its own
// session's display view and nothing else (404), the patient WebSocket of its session only.
#include <gtest/gtest.h>

#include <chrono>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "server/api/access_policy.hpp"
#include "server/api/api_routes.hpp"
#include "server/json/plan_json.hpp"
#include "tests/unit/db/test_support.hpp"
#include "tests/unit/server/api/open_services.hpp"

namespace bead::server {
namespace {

using nlohmann::json;
using namespace std::chrono_literals;

Principal admin_principal() {
  Principal p;
  p.user = "admin";
  p.role = "admin";
  return p;
}

class DisplayAccessTest : public ::testing::Test {
 protected:
  void SetUp() override {
    services_ = testing::open_services(dir_.file("bead.db"));
    ASSERT_TRUE(services_);
    AuthConfig auth_config;
    auth_config.db_path = dir_.file("bead.db");
    auto auth = AuthService::open(auth_config);
    ASSERT_TRUE(auth.ok()) << auth.error().message;
    auth_ = std::move(*auth);
    ApiRoutesConfig config;
    config.auth = auth_.get();
    router_ = std::make_unique<Router>();
    add_api_routes(*router_, *services_, config);

    auto patient = services_->patients.create_patient(
        {{"display_name", "  Anna Maria Berg"}, {"affected_side", "left"}}, admin_);
    ASSERT_TRUE(patient.ok()) << patient.error().message;
    patient_id_ = patient->at("id").get<std::int64_t>();
    session_id_ = new_session();
    other_session_id_ = new_session();
  }
  void TearDown() override { router_.reset(); }

  std::int64_t new_session() {
    auto session = services_->sessions->create_session(
        {{"patient_id", patient_id_}, {"plan", demo_plan_json()}, {"pacing", "fast"}}, admin_);
    EXPECT_TRUE(session.ok()) << session.error().message;
    return session.ok() ? session->at("id").get<std::int64_t>() : 0;
  }

  // The request through the router, its deferred parts run here.
  Response call(http::verb verb, const std::string& target, std::optional<Principal> who,
                const std::string& body = "") {
    Request request{verb, target, 11};
    if (!body.empty()) {
      request.set(http::field::content_type, "application/json");
      request.body() = body;
      request.prepare_payload();
    }
    auto match = router_->match(verb, target);
    Reply reply = router_->dispatch(request, who, "10.1.2.3");
    while (reply.later) {
      const RequestContext c{request, match.params, who, "10.1.2.3",
                             std::chrono::steady_clock::now()};
      auto later = std::move(reply.later);
      reply = later(c);
    }
    return reply;
  }
  static json body_of(const Response& res) { return json::parse(res.body(), nullptr, false); }

  Principal display_of(std::int64_t session_id, std::string* token = nullptr) {
    auto issued = auth_->displays().issue(session_id);
    EXPECT_TRUE(issued.ok());
    if (token != nullptr) *token = issued->token;
    auto who = auth_->authenticate(issued->token);
    EXPECT_TRUE(who.ok());
    return *who;
  }

  void end_session(std::int64_t id) {
    ASSERT_TRUE(services_->sessions->command(id, engine::SessionCommand::start).ok());
    const auto deadline = std::chrono::steady_clock::now() + 60s;
    while (std::chrono::steady_clock::now() < deadline) {
      auto s = services_->sessions->get_session(id);
      ASSERT_TRUE(s.ok());
      if (session_has_ended(*s)) return;
      std::this_thread::sleep_for(20ms);
    }
    FAIL() << "session " << id << " did not end";
  }

  db::testing::TempDir dir_;
  const Principal admin_ = admin_principal();
  std::unique_ptr<Services> services_;
  std::unique_ptr<AuthService> auth_;
  std::unique_ptr<Router> router_;
  std::int64_t patient_id_ = 0;
  std::int64_t session_id_ = 0;
  std::int64_t other_session_id_ = 0;
};

TEST(DisplayAccessPolicy, TheCodesExchangeIsOpenTheRestFollowTheSessionRule) {
  EXPECT_EQ(access_for("/api/displays/exchange"), RouteAccess::open);
  EXPECT_EQ(access_for("/api/sessions/{id}/display"), RouteAccess::session);
  EXPECT_EQ(access_for("/api/sessions/{id}/displays"), RouteAccess::session);
  EXPECT_EQ(access_for("/api/sessions/{id}/displays/{display_id}"), RouteAccess::session);
}

TEST_F(DisplayAccessTest, APatientScreenReadsItsSessionsDisplayViewAndNothingElse) {
  const Principal display = display_of(session_id_);
  const std::string own = "/api/sessions/" + std::to_string(session_id_);
  auto view = call(http::verb::get, own + "/display", display);
  ASSERT_EQ(view.result(), http::status::ok) << view.body();
  const json v = body_of(view);
  EXPECT_EQ(v.at("session_id"), session_id_);
  EXPECT_EQ(v.at("state"), "created");
  EXPECT_EQ(v.at("first_name"), "Anna") << "the first word of the display name, nothing more";
  EXPECT_EQ(v.at("affected_side"), "left");
  EXPECT_EQ(v.at("trials_total"), 8);
  EXPECT_TRUE(v.at("plan").is_object());
  EXPECT_EQ(v.at("websocket"), "/ws/sessions/" + std::to_string(session_id_) + "/patient");
  EXPECT_EQ(v.size(), 7u) << v.dump();

  const std::string other = "/api/sessions/" + std::to_string(other_session_id_);
  for (const auto& [verb, target] : std::vector<std::pair<http::verb, std::string>>{
           {http::verb::get, "/api/patients"},
           {http::verb::get, "/api/patients/" + std::to_string(patient_id_)},
           {http::verb::get, own},
           {http::verb::get, own + "/displays"},
           {http::verb::post, own + "/displays"},
           {http::verb::get, own + "/events"},
           {http::verb::post, own + "/start"},
           {http::verb::post, own + "/stop"},  // an io route, decided from memory
           {http::verb::get, other + "/display"},
           {http::verb::get, "/api/auth/me"},
           {http::verb::get, "/api/users"},
           {http::verb::get, "/api/demo-plan"}}) {
    auto refused = call(verb, target, display);
    EXPECT_EQ(refused.result(), http::status::not_found) << target << ": " << refused.body();
    EXPECT_EQ(body_of(refused)["error"]["code"], "not_found") << target;
  }
  auto still = services_->sessions->get_session(session_id_);
  ASSERT_TRUE(still.ok());
  EXPECT_EQ(still->at("state"), "created") << "the refused start did nothing";

  auto admin_view = call(http::verb::get, own + "/display", admin_);
  EXPECT_EQ(admin_view.result(), http::status::ok) << "who may see the session may see its view";
}

TEST_F(DisplayAccessTest, TheTherapistMakesListsAndRevokesDisplays) {
  const std::string own = "/api/sessions/" + std::to_string(session_id_);
  auto made = call(http::verb::post, own + "/displays", admin_);
  ASSERT_EQ(made.result(), http::status::created) << made.body();
  const json d = body_of(made);
  const std::string id = d.at("id");
  EXPECT_EQ(d.at("session_id"), session_id_);
  EXPECT_EQ(d.at("url"), "/patient?code=" + d.at("code").get<std::string>());
  EXPECT_EQ(d.at("websocket"), "/ws/sessions/" + std::to_string(session_id_) + "/patient");
  EXPECT_TRUE(DisplayRegistry::is_display_token(d.at("token").get<std::string>()));

  auto exchanged = call(http::verb::post, "/api/displays/exchange", std::nullopt,
                        json{{"code", d.at("code")}}.dump());
  ASSERT_EQ(exchanged.result(), http::status::ok) << exchanged.body();
  const json e = body_of(exchanged);
  EXPECT_EQ(e.at("display_id"), id);
  EXPECT_EQ(e.at("session_id"), session_id_);
  EXPECT_EQ(e.at("first_name"), "Anna");
  const std::string cookie(exchanged[http::field::set_cookie]);
  EXPECT_EQ(cookie.rfind("bead_display=display_", 0), 0u) << cookie;
  EXPECT_NE(cookie.find("; Path=/; Max-Age="), std::string::npos) << cookie;
  EXPECT_NE(cookie.find("; HttpOnly; SameSite=Strict"), std::string::npos) << cookie;
  EXPECT_EQ(cookie.find("Secure"), std::string::npos) << "no TLS here";

  auto reused = call(http::verb::post, "/api/displays/exchange", std::nullopt,
                     json{{"code", d.at("code")}}.dump());
  EXPECT_EQ(reused.result(), http::status::not_found);
  EXPECT_EQ(body_of(reused)["error"]["field"], "code");
  for (const char* bad :
       {R"({"code": "ABC"})", R"({"code": 123456})", R"({})", R"({"code": "ABC234", "x": 1})"}) {
    auto malformed = call(http::verb::post, "/api/displays/exchange", std::nullopt, bad);
    EXPECT_EQ(malformed.result(), http::status::unprocessable_entity) << bad;
  }

  auto list = call(http::verb::get, own + "/displays", admin_);
  ASSERT_EQ(list.result(), http::status::ok);
  const json l = body_of(list);
  ASSERT_EQ(l.at("displays").size(), 1u);
  EXPECT_EQ(l["displays"][0].at("id"), id);
  EXPECT_EQ(l["displays"][0].at("active"), true);
  EXPECT_EQ(l["displays"][0].at("revoked"), false);
  EXPECT_EQ(l["displays"][0].at("code_used"), true);
  EXPECT_EQ(l["displays"][0].at("connected"), false);

  auto unknown = call(http::verb::delete_, own + "/displays/0000", admin_);
  EXPECT_EQ(unknown.result(), http::status::not_found);
  EXPECT_EQ(body_of(unknown)["error"]["field"], "display_id");
  auto foreign =
      call(http::verb::delete_,
           "/api/sessions/" + std::to_string(other_session_id_) + "/displays/" + id, admin_);
  EXPECT_EQ(foreign.result(), http::status::not_found) << "a display only through its session";
  auto revoked = call(http::verb::delete_, own + "/displays/" + id, admin_);
  ASSERT_EQ(revoked.result(), http::status::ok) << revoked.body();
  EXPECT_EQ(body_of(revoked), (json{{"id", id}, {"revoked", true}}));
  EXPECT_FALSE(auth_->displays().valid(id));

  for (int i = 0; i < 4; ++i)
    ASSERT_EQ(call(http::verb::post, own + "/displays", admin_).result(), http::status::created);
  auto fifth = call(http::verb::post, own + "/displays", admin_);
  EXPECT_EQ(fifth.result(), http::status::conflict) << fifth.body();
}

TEST_F(DisplayAccessTest, ASessionThatHasEndedEndsItsDisplays) {
  std::string token;
  const Principal display = display_of(session_id_, &token);
  end_session(session_id_);
  const std::string own = "/api/sessions/" + std::to_string(session_id_);
  auto view = call(http::verb::get, own + "/display", display);
  EXPECT_EQ(view.result(), http::status::unauthorized) << view.body();
  EXPECT_EQ(view[http::field::www_authenticate], "Bearer");
  EXPECT_FALSE(auth_->displays().valid(display.display_id));
  EXPECT_FALSE(auth_->authenticate(token).ok());
  auto made = call(http::verb::post, own + "/displays", admin_);
  EXPECT_EQ(made.result(), http::status::conflict) << made.body();
  EXPECT_EQ(call(http::verb::get, own + "/display", admin_).result(), http::status::ok);
}

TEST_F(DisplayAccessTest, APatientScreenOpensOnlyThePatientSocketOfItsSession) {
  auto& sessions = *services_->sessions;
  DisplayRegistry* displays = &auth_->displays();
  const Principal display = display_of(session_id_);
  EXPECT_TRUE(
      check_live_socket(LiveSocket::patient, sessions, displays, display, session_id_).ok());
  EXPECT_EQ(
      check_live_socket(LiveSocket::session, sessions, displays, display, session_id_).error().code,
      engine::ErrorCode::not_found);
  EXPECT_EQ(check_live_socket(LiveSocket::patient, sessions, displays, display, other_session_id_)
                .error()
                .code,
            engine::ErrorCode::not_found);
  for (auto socket : {LiveSocket::session, LiveSocket::patient})
    EXPECT_TRUE(check_live_socket(socket, sessions, displays, admin_, session_id_).ok());
  Principal stranger;
  stranger.user = "bob";
  stranger.role = "therapist";
  stranger.user_id = 99;
  EXPECT_EQ(check_live_socket(LiveSocket::patient, sessions, displays, stranger, session_id_)
                .error()
                .code,
            engine::ErrorCode::not_found);

  end_session(session_id_);
  EXPECT_EQ(
      check_live_socket(LiveSocket::patient, sessions, displays, display, session_id_).error().code,
      engine::ErrorCode::unauthorized);
  EXPECT_FALSE(displays->valid(display.display_id));
}

}  // namespace
}  // namespace bead::server
