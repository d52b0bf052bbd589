#include "server/http/router.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace bead::server {
namespace {

using nlohmann::json;

Handler named(std::string name) {
  return [name](const RequestContext& c) {
    json params = json::object();
    for (const auto& [k, v] : c.params.path) params[k] = v;
    json query = json::object();
    for (const auto& [k, v] : c.params.query) query[k] = v;
    return json_response(http::status::ok, {{"route", name}, {"params", params}, {"query", query}});
  };
}

Request make_request(http::verb verb, std::string target) {
  Request req{verb, target, 11};
  return req;
}

json body_of(const Response& res) {
  return json::parse(res.body());
}

TEST(Router, MatchesLiteralsAndParams) {
  Router router;
  router.add(http::verb::get, "/api/patients", named("list"));
  router.add(http::verb::get, "/api/patients/{id}", named("one"));
  router.add(http::verb::get, "/api/patients/{id}/sessions", named("sessions"));

  auto m = router.match(http::verb::get, "/api/patients/12/sessions");
  ASSERT_EQ(m.status, Router::MatchStatus::found);
  EXPECT_EQ(m.params.path_param("id"), "12");

  const auto res = router.dispatch(make_request(http::verb::get, "/api/patients/12"), {}, "");
  EXPECT_EQ(body_of(res)["route"], "one");
  EXPECT_EQ(body_of(res)["params"]["id"], "12");
  EXPECT_EQ(
      body_of(router.dispatch(make_request(http::verb::get, "/api/patients"), {}, ""))["route"],
      "list");
}

TEST(Router, DecodesParamsAndQuery) {
  Router router;
  router.add(http::verb::get, "/api/files/{name}", named("file"));
  const auto res = router.dispatch(
      make_request(http::verb::get, "/api/files/a%20b%2Fc?format=csv&q=x+y%21&flag"), {}, "");
  ASSERT_EQ(res.result(), http::status::ok);
  const auto body = body_of(res);
  EXPECT_EQ(body["params"]["name"], "a b/c");
  EXPECT_EQ(body["query"], (json{{"format", "csv"}, {"q", "x y!"}, {"flag", ""}}));
}

TEST(Router, UnknownPathIs404AndWrongVerbIs405) {
  Router router;
  router.add(http::verb::get, "/api/sessions/{id}", named("get"));
  router.add(http::verb::post, "/api/sessions/{id}/start", named("start"));
  router.add(http::verb::delete_, "/api/sessions/{id}", named("delete"));

  const auto missing = router.dispatch(make_request(http::verb::get, "/api/nothing"), {}, "");
  EXPECT_EQ(missing.result(), http::status::not_found);
  EXPECT_EQ(body_of(missing)["error"]["code"], "not_found");

  const auto wrong = router.dispatch(make_request(http::verb::put, "/api/sessions/3"), {}, "");
  EXPECT_EQ(wrong.result(), http::status::method_not_allowed);
  EXPECT_EQ(body_of(wrong)["error"]["code"], "method_not_allowed");
  EXPECT_EQ(wrong[http::field::allow], "DELETE, GET, HEAD");

  // A trailing slash, an empty param or a longer path do not match.
  EXPECT_EQ(router.match(http::verb::get, "/api/sessions/3/").status,
            Router::MatchStatus::not_found);
  EXPECT_EQ(router.match(http::verb::get, "/api/sessions/").status, Router::MatchStatus::not_found);
  EXPECT_EQ(router.match(http::verb::get, "/api/sessions/3/x").status,
            Router::MatchStatus::not_found);
  EXPECT_EQ(router.match(http::verb::get, "/api/sessions/%zz").status,
            Router::MatchStatus::not_found);
}

TEST(Router, LiteralSegmentsWinOverParams) {
  Router router;
  router.add(http::verb::get, "/api/sessions/{id}", named("by_id"));
  router.add(http::verb::get, "/api/sessions/active", named("active"));
  router.add(http::verb::get, "/api/{kind}/{id}", named("generic"));
  EXPECT_EQ(body_of(router.dispatch(make_request(http::verb::get, "/api/sessions/active"), {},
                                    ""))["route"],
            "active");
  EXPECT_EQ(
      body_of(router.dispatch(make_request(http::verb::get, "/api/sessions/4"), {}, ""))["route"],
      "by_id");
  EXPECT_EQ(
      body_of(router.dispatch(make_request(http::verb::get, "/api/plans/4"), {}, ""))["route"],
      "generic");
}

TEST(Router, RejectsBadPatterns) {
  Router router;
  EXPECT_THROW(router.add(http::verb::get, "api/x", named("x")), std::invalid_argument);
  EXPECT_THROW(router.add(http::verb::get, "/api/{id", named("x")), std::invalid_argument);
  EXPECT_THROW(router.add(http::verb::get, "/api/x{id}", named("x")), std::invalid_argument);
  EXPECT_THROW(router.add(http::verb::get, "/api/{}", named("x")), std::invalid_argument);
  EXPECT_THROW(router.add(http::verb::get, "/api/{a}/{a}", named("x")), std::invalid_argument);
  EXPECT_THROW(router.add(http::verb::get, "/ws/sessions", named("x")), std::invalid_argument);
  EXPECT_THROW(router.add_websocket("/api/live", WsHandlers{}), std::invalid_argument);
  router.add(http::verb::get, "/api/p/{id}", named("x"));
  EXPECT_THROW(router.add(http::verb::get, "/api/p/{other}", named("y")), std::invalid_argument);
  EXPECT_NO_THROW(router.add(http::verb::post, "/api/p/{id}", named("y")));
}

TEST(Router, HandlerExceptionBecomes500) {
  Router router;
  router.add(http::verb::get, "/api/boom",
             [](const RequestContext&) -> Response { throw std::runtime_error("kaput\nline 2"); });
  const auto res = router.dispatch(make_request(http::verb::get, "/api/boom"), {}, "");
  EXPECT_EQ(res.result(), http::status::internal_server_error);
  EXPECT_EQ(body_of(res)["error"]["code"], "internal_error");
}

TEST(Router, PassesPrincipalAndRemoteAddress) {
  Router router;
  router.add(http::verb::get, "/api/me", [](const RequestContext& c) {
    return json_response(http::status::ok, {{"user", c.principal ? c.principal->user : ""},
                                            {"remote", c.remote_address}});
  });
  const auto res = router.dispatch(make_request(http::verb::get, "/api/me"),
                                   Principal{"ann", "therapist", 0, ""}, "10.0.0.2");
  EXPECT_EQ(body_of(res), (json{{"user", "ann"}, {"remote", "10.0.0.2"}}));
}

TEST(Router, MatchesWebSocketRoutes) {
  Router router;
  router.add_websocket("/ws/sessions/{id}", WsHandlers{});
  const auto m = router.match_websocket("/ws/sessions/9?x=1");
  ASSERT_NE(m.handlers, nullptr);
  EXPECT_EQ(m.params.path_param("id"), "9");
  EXPECT_EQ(m.params.query_param("x"), "1");
  EXPECT_EQ(router.match_websocket("/ws/other").handlers, nullptr);
}

TEST(Router, SplitPath) {
  EXPECT_EQ(split_path("/"), std::vector<std::string>{});
  EXPECT_EQ(split_path("/a/b%2Fc"), (std::vector<std::string>{"a", "b/c"}));
  EXPECT_EQ(split_path("/a/"), (std::vector<std::string>{"a", ""}));
  EXPECT_FALSE(split_path("relative"));
  EXPECT_FALSE(split_path("/%g0"));
}

}  // namespace
}  // namespace bead::server
