// The security headers (server/http/security_headers): the policy itself, and that every kind of
// response of a running plain server carries it (the TLS side is in http_server_tls_test).
#include "server/http/security_headers.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "tests/unit/db/test_support.hpp"
#include "tests/unit/server/test_client.hpp"

namespace bead::server {
namespace {

using namespace test;
using db::testing::TempDir;

constexpr const char* kCsp = "Content-Security-Policy";

Response with_type(std::string_view type) {
  return text_response(http::status::ok, "x", type);
}

TEST(SecurityHeaders, EveryResponseGetsNosniffAndAReferrerPolicy) {
  Response res = json_response(http::status::ok, {{"ok", true}});
  add_security_headers(res.base(), false);
  EXPECT_EQ(res["X-Content-Type-Options"], "nosniff");
  EXPECT_EQ(res["Referrer-Policy"], "same-origin");
  EXPECT_EQ(res.find("Strict-Transport-Security"), res.end()) << "no HSTS over plain HTTP";
  EXPECT_EQ(res.find(kCsp), res.end()) << "JSON is no document";
}

TEST(SecurityHeaders, TlsAddsStrictTransportSecurity) {
  Response res = json_response(http::status::not_found, {});
  add_security_headers(res.base(), true);
  EXPECT_EQ(res["Strict-Transport-Security"], "max-age=31536000");
  EXPECT_EQ(res["X-Content-Type-Options"], "nosniff");
}

TEST(SecurityHeaders, DocumentsWithoutAPolicyGetTheStrictOne) {
  for (const char* type : {"text/html; charset=utf-8", "TEXT/HTML", " text/html ;charset=utf-8",
                           "image/svg+xml", "application/xhtml+xml"}) {
    Response res = with_type(type);
    add_security_headers(res.base(), false);
    EXPECT_EQ(res[kCsp], kDocumentPolicy) << type;
  }
  EXPECT_NE(std::string{kDocumentPolicy}.find("frame-ancestors 'none'"), std::string::npos);
  EXPECT_NE(std::string{kDocumentPolicy}.find("default-src 'none'"), std::string::npos);
  for (const char* type :
       {"text/plain; charset=utf-8", "text/javascript; charset=utf-8", "text/css; charset=utf-8",
        "text/csv", "application/pdf", "text/htmlx", "application/octet-stream"}) {
    Response res = with_type(type);
    add_security_headers(res.base(), false);
    EXPECT_EQ(res.find(kCsp), res.end()) << type;
  }
}

TEST(SecurityHeaders, APolicySetByTheProducerIsKept) {
  Response res = with_type("text/html; charset=utf-8");
  res.set(kCsp, "default-src 'self'; frame-ancestors 'none'");
  add_security_headers(res.base(), true);
  EXPECT_EQ(res[kCsp], "default-src 'self'; frame-ancestors 'none'");
  EXPECT_EQ(std::distance(res.base().equal_range(kCsp).first, res.base().equal_range(kCsp).second),
            1);
}

TEST(SecurityHeaders, ScriptHashesAreBase64OfTheSha256) {
  // The example of the CSP specification.
  EXPECT_EQ(script_hash_source("alert('Hello, world.');"),
            "'sha256-qznLcsROx4GACP2dm0UCKCzCG+HiZ1guq6ZZDob/Tng='");
  EXPECT_EQ(script_hash_source(""), "'sha256-47DEQpj8HBSa+/TImW+5JCeuQeRkm5NMpJWZG3hSuFU='");
}

TEST(SecurityHeaders, InlineScriptsAreFoundAndScriptsWithSrcLeftOut) {
  const std::string html =
      "<!doctype html><head>\n"
      "<script type=\"importmap\">{\"imports\": {\"three\": \"/vendor/three/three.module.js\"}}"
      "</script>\n"
      "<script type=\"module\" src=\"/js/app.js\"></script>\n"
      "<SCRIPT SRC='/x.js'></SCRIPT>\n"
      "<script data-note=\"a > b\">\r\nlet a = 1;\r\n</Script>\n"
      "<scripts>not a script</scripts><script-x>nor this</script-x>\n"
      "<script src>/* an empty src still loads nothing inline */</script>\n"
      "<script data-src=\"x\">2</script>\n";
  const auto scripts = inline_scripts(html);
  ASSERT_EQ(scripts.size(), 3u);
  EXPECT_EQ(scripts[0], R"({"imports": {"three": "/vendor/three/three.module.js"}})");
  EXPECT_EQ(scripts[1], "\nlet a = 1;\n") << "CR LF is hashed as the parser leaves it: LF";
  EXPECT_EQ(scripts[2], "2");
  EXPECT_TRUE(inline_scripts("<p>no script</p><script>unterminated").empty());
}

TEST(SecurityHeaders, APagePolicyAllowsItsOwnInlineScriptsAndNothingFramesIt) {
  const std::string policy = page_policy(
      "<script type=\"importmap\">{\"imports\": {\"three\": \"/vendor/three/three.module.js\"}}"
      "</script><script>\nlet a = 1;\n</script><script src=\"/js/app.js\"></script>");
  EXPECT_EQ(policy,
            "default-src 'self'; script-src 'self' "
            "'sha256-bjti+b6l9xLljm61N60myWwZZPOiJKRDUBnzgUGvVhc=' "
            "'sha256-wCpX6PRaV2tYabHPuD0EVrhGyeiYQpOhQOJ8OhOtDwA='; img-src 'self' data:; "
            "object-src 'none'; base-uri 'none'; form-action 'self'; frame-ancestors 'none'");
  EXPECT_EQ(page_policy("<p>static</p>").find("'sha256-"), std::string::npos);
  EXPECT_EQ(page_policy("<p>static</p>").find("unsafe"), std::string::npos);
}

// --- over real connections ---------------------------------------------------------------

class PieceStream final : public BodyStream {
 public:
  engine::Result<bool> next(std::string& out) override {
    out += "a,b\n";
    return ++sent_ < 3;
  }

 private:
  int sent_ = 0;
};

class SecurityHeadersServed : public ::testing::Test {
 protected:
  void SetUp() override {
    std::filesystem::create_directories(dir_.path() / "js");
    std::ofstream{dir_.path() / "index.html"}
        << "<!doctype html><script type=\"importmap\">{}</script><p>bead</p>";
    std::ofstream{dir_.path() / "js" / "app.js"} << "export {};";
    router_.add(http::verb::get, "/healthz",
                [](const RequestContext&) { return json_response(http::status::ok, {}); });
    router_.add(http::verb::get, "/api/report", [](const RequestContext&) {
      return text_response(http::status::ok, "<!doctype html><p>report</p>",
                           "text/html; charset=utf-8");
    });
    router_.add(http::verb::get, "/api/stream", [](const RequestContext&) {
      Response head{http::status::ok, 11};
      head.set(http::field::content_type, "text/csv");
      return Reply(std::move(head), std::make_shared<PieceStream>());
    });
  }
  TempDir dir_;
  Router router_;
};

void expect_common(const ClientResponse& res, const std::string& what) {
  EXPECT_EQ(res["X-Content-Type-Options"], "nosniff") << what;
  EXPECT_EQ(res["Referrer-Policy"], "same-origin") << what;
  EXPECT_EQ(res.find("Strict-Transport-Security"), res.end()) << what << ": plain HTTP";
}

TEST_F(SecurityHeadersServed, EveryKindOfResponseCarriesThem) {
  ServerConfig config;
  config.web_root = dir_.path().string();
  RunningServer server{router_, config};
  HttpClient client{server.port()};

  const auto page = client.request(http::verb::get, "/");
  EXPECT_EQ(page.result(), http::status::ok);
  expect_common(page, "the dashboard page");
  EXPECT_EQ(page[kCsp], page_policy("<script type=\"importmap\">{}</script>"));
  EXPECT_NE(page[kCsp].find(script_hash_source("{}")), std::string::npos) << page[kCsp];

  const auto head = client.request(http::verb::head, "/index.html");
  EXPECT_EQ(head[kCsp], page[kCsp]);
  EXPECT_TRUE(head.body().empty());

  const auto script = client.request(http::verb::get, "/js/app.js");
  expect_common(script, "a script");
  EXPECT_EQ(script.find(kCsp), script.end());

  const auto report = client.request(http::verb::get, "/api/report");
  expect_common(report, "an HTML report");
  EXPECT_EQ(report[kCsp], kDocumentPolicy);

  const auto streamed = client.request(http::verb::get, "/api/stream");
  EXPECT_TRUE(streamed.chunked());
  EXPECT_EQ(streamed.body(), "a,b\na,b\na,b\n");
  expect_common(streamed, "a streamed reply");

  expect_common(client.request(http::verb::get, "/healthz"), "JSON");
  expect_common(client.request(http::verb::get, "/missing.js"), "a 404");
  expect_common(client.request(http::verb::get, "/api/nothing"), "an API 404");

  HttpClient bad{server.port()};
  ASSERT_FALSE(bad.connect());
  ClientResponse refused;
  ASSERT_FALSE(bad.write_and_read("GET / HTTP/1.1\r\nContent-Length: zz\r\n\r\n", refused));
  EXPECT_EQ(refused.result(), http::status::bad_request);
  expect_common(refused, "a refused request");
}

}  // namespace
}  // namespace bead::server
