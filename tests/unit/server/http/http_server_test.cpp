#include "server/http/http_server.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include "gate.hpp"
#include "tests/unit/server/test_client.hpp"

namespace bead::server {
namespace {

using namespace test;
using nlohmann::json;
namespace fs = std::filesystem;

json body_of(const ClientResponse& res) {
  return json::parse(res.body(), nullptr, false);
}

Router api_router() {
  Router router;
  router.add(http::verb::get, "/healthz", [](const RequestContext& c) {
    return json_response(http::status::ok,
                         {{"status", "ok"}, {"authenticated", c.principal.has_value()}});
  });
  router.add(http::verb::get, "/api/patients/{id}/sessions", [](const RequestContext& c) {
    json query = json::object();
    for (const auto& [k, v] : c.params.query) query[k] = v;
    return json_response(http::status::ok, {{"id", c.params.path_param("id")},
                                            {"query", query},
                                            {"user", c.principal ? c.principal->user : ""},
                                            {"remote", c.remote_address}});
  });
  router.add(http::verb::post, "/api/echo", [](const RequestContext& c) {
    return text_response(http::status::ok, c.request.body(), "text/plain");
  });
  router.add(http::verb::get, "/api/boom",
             [](const RequestContext&) -> Response { throw std::runtime_error("boom"); });
  return router;
}

TEST(HttpServer, RoutesParamsAndQueryOverRealConnections) {
  Router router = api_router();
  RunningServer server{router};
  ASSERT_NE(server.port(), 0);
  HttpClient client{server.port()};
  const auto res = client.request(http::verb::get, "/api/patients/42/sessions?limit=5&q=a%20b+c");
  EXPECT_EQ(res.result(), http::status::ok);
  EXPECT_EQ(res[http::field::content_type], "application/json");
  EXPECT_EQ(body_of(res), (json{{"id", "42"},
                                {"query", {{"limit", "5"}, {"q", "a b c"}}},
                                {"user", "local"},
                                {"remote", "127.0.0.1"}}));
  // Keep-alive: the same connection answers again.
  const auto echo = client.request(http::verb::post, "/api/echo", "hello");
  EXPECT_EQ(echo.body(), "hello");
  EXPECT_TRUE(echo.keep_alive());
}

TEST(HttpServer, UnknownIs404WrongVerbIs405) {
  Router router = api_router();
  RunningServer server{router};
  HttpClient client{server.port()};
  const auto missing = client.request(http::verb::get, "/api/nothing");
  EXPECT_EQ(missing.result(), http::status::not_found);
  EXPECT_EQ(body_of(missing)["error"]["code"], "not_found");
  const auto wrong = client.request(http::verb::delete_, "/api/patients/1/sessions");
  EXPECT_EQ(wrong.result(), http::status::method_not_allowed);
  EXPECT_EQ(body_of(wrong)["error"]["code"], "method_not_allowed");
  EXPECT_EQ(wrong[http::field::allow], "GET, HEAD");
  const auto ws_plain = client.request(http::verb::get, "/ws/nothing");
  EXPECT_EQ(ws_plain.result(), http::status::not_found);
}

TEST(HttpServer, HandlerExceptionIs500AndTheServerGoesOn) {
  Router router = api_router();
  RunningServer server{router};
  HttpClient client{server.port()};
  const auto res = client.request(http::verb::get, "/api/boom");
  EXPECT_EQ(res.result(), http::status::internal_server_error);
  EXPECT_EQ(body_of(res)["error"]["code"], "internal_error");
  EXPECT_EQ(client.request(http::verb::get, "/healthz").result(), http::status::ok);
}

// Pieces "0:...", "1:...", ...; with `fail_at`, an error instead of that piece.
class CountingStream final : public BodyStream {
 public:
  CountingStream(int pieces, int fail_at = -1) : pieces_(pieces), fail_at_(fail_at) {}
  engine::Result<bool> next(std::string& out) override {
    if (i_ == fail_at_)
      return engine::Error{engine::ErrorCode::internal_error, "the disk went away", ""};
    out += std::to_string(i_) + ":" + std::string(10'000, static_cast<char>('a' + i_ % 26));
    return ++i_ < pieces_;
  }

 private:
  int pieces_, fail_at_, i_ = 0;
};

std::string counting_body(int pieces) {
  std::string all;
  for (int i = 0; i < pieces; ++i)
    all += std::to_string(i) + ":" + std::string(10'000, static_cast<char>('a' + i % 26));
  return all;
}

Router streaming_router() {
  Router router;
  router.add(http::verb::get, "/api/stream", [](const RequestContext& c) {
    Response head{http::status::ok, 11};
    head.set(http::field::content_type, "text/csv");
    const int fail_at = c.params.query_param("fail") ? 3 : -1;
    return Reply(std::move(head), std::make_shared<CountingStream>(50, fail_at));
  });
  router.add(http::verb::get, "/api/plain",
             [](const RequestContext&) { return text_response(http::status::ok, "plain"); });
  return router;
}

TEST(HttpServer, AStreamedReplyIsSentChunkedAndTheConnectionStaysUsable) {
  Router router = streaming_router();
  RunningServer server{router};
  HttpClient client{server.port()};
  const auto res = client.request(http::verb::get, "/api/stream");
  EXPECT_EQ(res.result(), http::status::ok);
  EXPECT_TRUE(res.chunked());
  EXPECT_EQ(res.find(http::field::content_length), res.end());
  EXPECT_EQ(res[http::field::content_type], "text/csv");
  EXPECT_EQ(res.body(), counting_body(50));
  EXPECT_TRUE(res.keep_alive());
  EXPECT_EQ(client.request(http::verb::get, "/api/plain").body(), "plain");
}

TEST(HttpServer, AStreamedReplyToHttp10IsSentWholeUntilTheConnectionCloses) {
  Router router = streaming_router();
  RunningServer server{router};
  HttpClient client{server.port()};
  ASSERT_FALSE(client.connect());
  ASSERT_FALSE(client.write_raw("GET /api/stream HTTP/1.0\r\nHost: 127.0.0.1\r\n\r\n"));
  ClientResponse res;
  ASSERT_FALSE(client.read(res));
  EXPECT_EQ(res.version(), 10u);
  EXPECT_FALSE(res.chunked()) << "HTTP/1.0 has no chunked transfer coding";
  EXPECT_EQ(res.body(), counting_body(50));
  EXPECT_FALSE(res.keep_alive());
  EXPECT_EQ(res.find(http::field::content_length), res.end());
}

TEST(HttpServer, AStreamThatFailsCutsTheTransferInsteadOfEndingItCleanly) {
  Router router = streaming_router();
  RunningServer server{router};
  HttpClient client{server.port()};
  ASSERT_FALSE(client.connect());
  http::request<http::string_body> req{http::verb::get, "/api/stream?fail=1", 11};
  req.set(http::field::host, "127.0.0.1");
  ClientResponse res;
  const auto ec = client.send(req, res);
  EXPECT_TRUE(ec) << "the client must see an incomplete download, got a whole body of "
                  << res.body().size() << " bytes";
  HttpClient again{server.port()};
  EXPECT_EQ(again.request(http::verb::get, "/api/plain").body(), "plain");
}

ServerConfig small_limits() {
  ServerConfig config;
  config.body_limit = 1024;
  config.header_limit = 2048;
  return config;
}

TEST(HttpServer, OversizeBodyWithContentLengthIsAnswered413) {
  Router router = api_router();
  RunningServer server{router, small_limits()};
  HttpClient client{server.port()};
  ASSERT_FALSE(client.connect());
  // Announce 10 MiB and send only part of it: the answer comes without waiting for the rest.
  const std::string head =
      "POST /api/echo HTTP/1.1\r\nHost: x\r\nContent-Type: text/plain\r\n"
      "Content-Length: 10485760\r\n\r\n";
  ASSERT_FALSE(client.write_raw(head + std::string(4096, 'a')));
  ClientResponse res;
  ASSERT_FALSE(client.read(res));
  EXPECT_EQ(res.result(), http::status::payload_too_large);
  EXPECT_EQ(body_of(res)["error"]["code"], "body_too_large");
  EXPECT_FALSE(res.keep_alive());
  EXPECT_TRUE(client.closed_by_server());
}

TEST(HttpServer, OversizeBodySentInFullStillGetsItsAnswer) {
  Router router = api_router();
  RunningServer server{router};  // the default 1 MiB limit
  HttpClient client{server.port()};
  ASSERT_FALSE(client.connect());
  const std::string body(2 * 1024 * 1024, 'z');
  const std::string request =
      "POST /api/echo HTTP/1.1\r\nHost: x\r\nContent-Length: " + std::to_string(body.size()) +
      "\r\n\r\n" + body;
  ClientResponse res;
  const auto ec = client.write_and_read(request, res);
  ASSERT_FALSE(ec) << ec.message();
  EXPECT_EQ(res.result(), http::status::payload_too_large);
  EXPECT_EQ(body_of(res)["error"]["code"], "body_too_large");
}

TEST(HttpServer, OversizeChunkedBodyIsAnswered413) {
  Router router = api_router();
  RunningServer server{router, small_limits()};
  HttpClient client{server.port()};
  ASSERT_FALSE(client.connect());
  std::string request = "POST /api/echo HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: chunked\r\n\r\n";
  for (int i = 0; i < 4; ++i) request += "400\r\n" + std::string(1024, 'b') + "\r\n";
  ASSERT_FALSE(client.write_raw(request));
  ClientResponse res;
  ASSERT_FALSE(client.read(res));
  EXPECT_EQ(res.result(), http::status::payload_too_large);
  EXPECT_EQ(body_of(res)["error"]["code"], "body_too_large");
}

TEST(HttpServer, BodyWithinTheLimitAndExpectContinue) {
  Router router = api_router();
  RunningServer server{router, small_limits()};
  HttpClient client{server.port()};
  ASSERT_FALSE(client.connect());
  ASSERT_FALSE(client.write_raw(
      "POST /api/echo HTTP/1.1\r\nHost: x\r\nContent-Length: 5\r\nExpect: 100-continue\r\n\r\n"));
  ClientResponse interim;
  ASSERT_FALSE(client.read(interim));
  EXPECT_EQ(interim.result(), http::status::continue_);
  ASSERT_FALSE(client.write_raw("12345"));
  ClientResponse res;
  ASSERT_FALSE(client.read(res));
  EXPECT_EQ(res.result(), http::status::ok);
  EXPECT_EQ(res.body(), "12345");
}

TEST(HttpServer, OversizeHeaderIsAnswered431) {
  Router router = api_router();
  RunningServer server{router, small_limits()};
  HttpClient client{server.port()};
  ASSERT_FALSE(client.connect());
  ASSERT_FALSE(client.write_raw(
      "GET /healthz HTTP/1.1\r\nHost: x\r\nX-Big: " + std::string(4096, 'h') + "\r\n\r\n"));
  ClientResponse res;
  ASSERT_FALSE(client.read(res));
  EXPECT_EQ(res.result(), http::status::request_header_fields_too_large);
  EXPECT_EQ(body_of(res)["error"]["code"], "header_too_large");
}

TEST(HttpServer, MalformedRequestIs400) {
  Router router = api_router();
  RunningServer server{router};
  HttpClient client{server.port()};
  ASSERT_FALSE(client.connect());
  ASSERT_FALSE(client.write_raw("GET /healthz HTTP/1.1\r\nHost: x\r\nContent-Length: zz\r\n\r\n"));
  ClientResponse res;
  ASSERT_FALSE(client.read(res));
  EXPECT_EQ(res.result(), http::status::bad_request);
  EXPECT_EQ(body_of(res)["error"]["code"], "bad_request");
}

TEST(HttpServer, AuthenticatorGuardsApiButNotHealthzOrStaticFiles) {
  Router router = api_router();
  DenyAuthenticator deny;
  RunningServer server{router, {}, &deny};
  HttpClient client{server.port()};
  const auto api = client.request(http::verb::get, "/api/patients/1/sessions");
  EXPECT_EQ(api.result(), http::status::unauthorized);
  EXPECT_EQ(body_of(api)["error"]["code"], "unauthorized");
  // An encoded first segment is still /api.
  EXPECT_EQ(client.request(http::verb::get, "/%61pi/patients/1/sessions").result(),
            http::status::unauthorized);
  // Unknown /api paths do not reveal themselves before authentication.
  EXPECT_EQ(client.request(http::verb::get, "/api/nothing").result(), http::status::unauthorized);
  const auto health = client.request(http::verb::get, "/healthz");
  EXPECT_EQ(health.result(), http::status::ok);
  EXPECT_EQ(body_of(health)["authenticated"], false);
  // No web root: static paths are plain 404s, not 401s.
  EXPECT_EQ(client.request(http::verb::get, "/index.html").result(), http::status::not_found);
}

class HttpServerStatic : public ::testing::Test {
 protected:
  void SetUp() override {
    base_ = fs::temp_directory_path() / ("bead_http_static_" + std::to_string(::getpid()));
    fs::create_directories(base_ / "web" / "css");
    std::ofstream{base_ / "web" / "index.html"} << "<!doctype html><title>bead</title>";
    std::ofstream{base_ / "web" / "css" / "app.css"} << "body{margin:0}";
    std::ofstream{base_ / "secret.txt"} << "secret";
  }
  void TearDown() override { fs::remove_all(base_); }
  fs::path base_;
};

TEST_F(HttpServerStatic, ServesFilesWithContentTypeAndRefusesTraversal) {
  Router router = api_router();
  ServerConfig config;
  config.web_root = (base_ / "web").string();
  DenyAuthenticator deny;  // static files need no authentication
  RunningServer server{router, config, &deny};
  HttpClient client{server.port()};

  const auto index = client.request(http::verb::get, "/");
  EXPECT_EQ(index.result(), http::status::ok);
  EXPECT_EQ(index[http::field::content_type], "text/html; charset=utf-8");
  EXPECT_EQ(index[http::field::cache_control], "no-cache");
  EXPECT_EQ(index.body(), "<!doctype html><title>bead</title>");

  const auto css = client.request(http::verb::get, "/css/app.css");
  EXPECT_EQ(css[http::field::content_type], "text/css; charset=utf-8");
  EXPECT_EQ(css.body(), "body{margin:0}");

  const auto head = client.request(http::verb::head, "/css/app.css");
  EXPECT_EQ(head.result(), http::status::ok);
  EXPECT_EQ(head[http::field::content_length], "14");
  EXPECT_TRUE(head.body().empty());

  for (const char* target : {"/../secret.txt", "/css/../../secret.txt", "/%2e%2e/secret.txt",
                             "/css/%2E%2E%2F%2E%2E%2Fsecret.txt"}) {
    HttpClient fresh{server.port()};
    const auto res = fresh.request(http::verb::get, target);
    EXPECT_NE(res.result(), http::status::ok) << target;
    EXPECT_EQ(res.body().find("secret"), std::string::npos) << target;
  }
  EXPECT_EQ(client.request(http::verb::get, "/missing.js").result(), http::status::not_found);
}

TEST(HttpServer, StartFailsWithAMessageWhenThePortIsTaken) {
  Router router = api_router();
  RunningServer first{router};
  OpenAuthenticator open;
  ServerConfig config;
  config.port = first.port();
  HttpServer second{config, router, open};
  const auto started = second.start();
  ASSERT_FALSE(started);
  EXPECT_EQ(started.error().code, "listen_failed");
  EXPECT_NE(started.error().message.find(std::to_string(first.port())), std::string::npos)
      << started.error().message;
}

TEST(HttpServer, StopJoinsAndReleasesThePort) {
  Router router = api_router();
  OpenAuthenticator open;
  ServerConfig config;
  config.port = 0;
  HttpServer server{config, router, open};
  ASSERT_TRUE(server.start());
  const auto port = server.port();
  HttpClient client{port};
  EXPECT_EQ(client.request(http::verb::get, "/healthz").result(), http::status::ok);
  server.stop();
  server.stop();  // idempotent
  HttpClient after{port};
  EXPECT_TRUE(after.connect());  // refused: nobody listens any more
}

TEST(HttpServer, RunReturnsAfterStopFromAnotherThread) {
  Router router = api_router();
  OpenAuthenticator open;
  ServerConfig config;
  config.port = 0;
  HttpServer server{config, router, open};
  std::atomic<bool> returned{false};
  std::thread runner{[&] {
    EXPECT_TRUE(server.run());
    returned = true;
  }};
  ASSERT_TRUE(eventually([&] { return server.port() != 0; }));
  HttpClient client{server.port()};
  EXPECT_EQ(client.request(http::verb::get, "/healthz").result(), http::status::ok);
  EXPECT_FALSE(returned);
  server.stop();
  runner.join();
  EXPECT_TRUE(returned);
}

}  // namespace
}  // namespace bead::server

namespace bead::server {
namespace {

// Every pool thread held until released; the io routes must answer meanwhile.
using Blocker = bead::test::Gate;

Router blocking_router(Blocker& blocker) {
  Router router;
  router.add(http::verb::get, "/api/slow", [&blocker](const RequestContext&) {
    blocker.wait();
    return json_response(http::status::ok, {{"slow", true}});
  });
  router.add(
      http::verb::post, "/api/estop",
      [](const RequestContext& c) {
        return json_response(http::status::ok, {{"user", c.principal ? c.principal->user : ""}});
      },
      RouteThread::io);
  router.add(
      http::verb::post, "/api/deferred",
      [](const RequestContext&) {
        return Reply::defer([](const RequestContext&) {
          return json_response(http::status::ok, {{"later", true}});
        });
      },
      RouteThread::io);
  return router;
}

TEST(HttpServerPool, AnIoRouteAnswersWhileEveryPoolThreadWaits) {
  Blocker blocker;
  Router router = blocking_router(blocker);
  ServerConfig config;
  config.work = WorkPoolConfig{2, 8, "test-work"};
  RunningServer server{router, config};
  std::vector<std::thread> slow;
  std::atomic<int> slow_ok{0};
  for (int i = 0; i < 2; ++i) {
    slow.emplace_back([&] {
      HttpClient c{server.port()};
      if (c.request(http::verb::get, "/api/slow").result() == http::status::ok)
        slow_ok.fetch_add(1);
    });
  }
  ASSERT_TRUE(eventually([&] { return blocker.waiting.load() == 2; }));
  HttpClient client{server.port()};
  const auto res = client.request(http::verb::post, "/api/estop");
  EXPECT_EQ(res.result(), http::status::ok);
  EXPECT_EQ(body_of(res)["user"], "local") << "authenticated from memory";
  blocker.release();
  for (auto& t : slow) t.join();
  EXPECT_EQ(slow_ok.load(), 2);
  const auto later = client.request(http::verb::post, "/api/deferred");
  EXPECT_EQ(body_of(later)["later"], true) << "a deferred reply is finished on the pool";
}

TEST(HttpServerPool, AFullPoolAnswers503BusyWithRetryAfter) {
  Blocker blocker;
  Router router = blocking_router(blocker);
  WorkPool pool(WorkPoolConfig{1, 1, "test-work", 0});
  ServerConfig config;
  config.pool = &pool;
  RunningServer server{router, config};
  std::vector<std::thread> slow;
  const auto send_slow = [&] {
    slow.emplace_back([&] { HttpClient{server.port()}.request(http::verb::get, "/api/slow"); });
  };
  // One runs, then one waits: the queue is full.
  send_slow();
  const bool running = eventually([&] { return pool.figures().running == 1; });
  send_slow();
  const bool full = running && eventually([&] { return pool.figures().queued == 1; });
  EXPECT_TRUE(full);
  if (full) {
    HttpClient client{server.port()};
    const auto res = client.request(http::verb::get, "/api/slow");
    EXPECT_EQ(res.result(), http::status::service_unavailable);
    EXPECT_EQ(body_of(res)["error"]["code"], "busy");
    EXPECT_EQ(res[http::field::retry_after], "1");
  }
  blocker.release();
  for (auto& t : slow) t.join();
}

TEST(HttpServerPool, EveryAnswerNamesItsRequestIdAndA500HidesItsDetail) {
  Router router = api_router();
  RunningServer server{router};
  HttpClient client{server.port()};
  const auto ok = client.request(http::verb::get, "/healthz");
  const auto boom = client.request(http::verb::get, "/api/boom");
  EXPECT_FALSE(ok["X-Request-Id"].empty());
  EXPECT_NE(ok["X-Request-Id"], boom["X-Request-Id"]);
  EXPECT_EQ(body_of(boom)["error"]["request_id"], std::string(boom["X-Request-Id"]));
}

TEST(HttpServerPool, HeadOfAGetRouteSendsItsHeaderWithoutTheBody) {
  Router router = api_router();
  RunningServer server{router};
  HttpClient client{server.port()};
  const auto get = client.request(http::verb::get, "/api/patients/7/sessions");
  const auto head = client.request(http::verb::head, "/api/patients/7/sessions");
  EXPECT_EQ(head.result(), http::status::ok);
  EXPECT_EQ(head[http::field::content_length], std::to_string(get.body().size()));
  EXPECT_TRUE(head.body().empty());
}

TEST(HttpServerPool, AnUnsupportedTransferEncodingIs400AndClosesTheConnection) {
  Router router = api_router();
  RunningServer server{router};
  for (const std::string coding : {"xchunked", "gzip", "chunked, identity", "identity"}) {
    HttpClient client{server.port()};
    ASSERT_FALSE(client.connect());
    // Were the body read as a second request, the smuggled GET would be answered too.
    const std::string smuggled = "GET /healthz HTTP/1.1\r\nHost: x\r\n\r\n";
    ClientResponse res;
    ASSERT_FALSE(client.write_and_read("POST /api/echo HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: " +
                                           coding + "\r\n\r\n" + smuggled,
                                       res))
        << coding;
    EXPECT_EQ(res.result(), http::status::bad_request) << coding;
    EXPECT_EQ(body_of(res)["error"]["code"], "bad_request") << coding;
    EXPECT_TRUE(client.closed_by_server()) << coding << ": the connection must be closed";
  }
  HttpClient chunked{server.port()};
  ASSERT_FALSE(chunked.connect());
  ClientResponse res;
  ASSERT_FALSE(
      chunked.write_and_read("POST /api/echo HTTP/1.1\r\nHost: x\r\nTransfer-Encoding: "
                             "chunked\r\n\r\n2\r\nhi\r\n0\r\n\r\n",
                             res));
  EXPECT_EQ(res.result(), http::status::ok);
  EXPECT_EQ(res.body(), "hi");
}

}  // namespace
}  // namespace bead::server
