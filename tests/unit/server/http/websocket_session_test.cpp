#include "server/http/websocket_session.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <mutex>

#include "server/live/ws_hub.hpp"
#include "tests/unit/server/test_client.hpp"

namespace bead::server {
namespace {

using namespace test;
using nlohmann::json;

// A /ws/sessions/{id} endpoint like the API's: refuses ids other than 1..9, subscribes the
// connection to its id, answers {"echo": ...} to every message.
struct Endpoint {
  WsHub hub;
  std::atomic<int> opened{0};
  std::atomic<int> closed{0};
  std::mutex mutex;
  std::weak_ptr<WsConnection> last;
  std::string last_user;

  Router router() {
    Router r;
    WsHandlers ws;
    ws.accept = [](const RequestContext& c) -> std::optional<Response> {
      const auto id = c.params.path_param("id");
      if (id.size() != 1 || id[0] < '1' || id[0] > '9') {
        return error_response(http::status::not_found, engine::ErrorCode::not_found,
                              "no such session");
      }
      if (c.params.query_param("forbidden")) {
        return error_response(http::status::forbidden, engine::ErrorCode::forbidden, "not yours");
      }
      return std::nullopt;
    };
    ws.on_open = [this](std::shared_ptr<WsConnection> c, const RouteParams& p) {
      {
        std::lock_guard lock{mutex};
        last = c;
        last_user = c->principal() ? c->principal()->user : "";
      }
      hub.subscribe(std::stoll(std::string{p.path_param("id")}), c);
      c->send_text(R"({"type":"hello"})");
      ++opened;
    };
    ws.on_message = [](std::shared_ptr<WsConnection> c, const std::string& text) {
      if (text == "close me") return c->close();
      c->send_text(dump_json({{"echo", text}, {"id", c->params().path_param("id")}}));
    };
    ws.on_close = [this](std::shared_ptr<WsConnection> c) {
      hub.unsubscribe_all(*c);
      ++closed;
    };
    r.add_websocket("/ws/sessions/{id}", std::move(ws));
    return r;
  }
  std::shared_ptr<WsConnection> connection() {
    std::lock_guard lock{mutex};
    return last.lock();
  }
};

TEST(WebSocket, ConnectsReceivesPublishedFramesAndAnswersMessages) {
  Endpoint endpoint;
  Router router = endpoint.router();
  RunningServer server{router};
  WsClient client{server.port()};
  websocket::response_type handshake;
  ASSERT_FALSE(client.connect("/ws/sessions/3", &handshake));
  EXPECT_EQ(handshake.result(), http::status::switching_protocols);

  std::string text;
  ASSERT_FALSE(client.read(text));
  EXPECT_EQ(text, R"({"type":"hello"})");
  ASSERT_EQ(endpoint.hub.subscriber_count(3), 1u);
  EXPECT_EQ(endpoint.last_user, "local");

  EXPECT_EQ(endpoint.hub.publish(3, std::make_shared<const std::string>("frame-1"), true), 1u);
  EXPECT_EQ(endpoint.hub.publish(4, std::make_shared<const std::string>("other"), true), 0u);
  ASSERT_FALSE(client.read(text));
  EXPECT_EQ(text, "frame-1");

  ASSERT_FALSE(client.write("pause"));
  ASSERT_FALSE(client.read(text));
  EXPECT_EQ(json::parse(text), (json{{"echo", "pause"}, {"id", "3"}}));

  EXPECT_TRUE(eventually([&] { return endpoint.hub.frames_sent() >= 3; }));
  EXPECT_EQ(endpoint.hub.frames_dropped(), 0u);

  ASSERT_FALSE(client.close());
  EXPECT_TRUE(eventually([&] { return endpoint.closed.load() == 1; }));
  EXPECT_EQ(endpoint.hub.subscriber_count(3), 0u);
}

TEST(WebSocket, AcceptCanRefuseBeforeTheUpgrade) {
  Endpoint endpoint;
  Router router = endpoint.router();
  RunningServer server{router};
  {
    WsClient client{server.port()};
    websocket::response_type res;
    EXPECT_EQ(client.connect("/ws/sessions/77", &res), websocket::error::upgrade_declined);
    EXPECT_EQ(res.result(), http::status::not_found);
    EXPECT_EQ(json::parse(res.body())["error"]["code"], "not_found");
  }
  {
    WsClient client{server.port()};
    websocket::response_type res;
    EXPECT_EQ(client.connect("/ws/sessions/2?forbidden=1", &res),
              websocket::error::upgrade_declined);
    EXPECT_EQ(res.result(), http::status::forbidden);
  }
  {
    WsClient client{server.port()};
    websocket::response_type res;
    EXPECT_EQ(client.connect("/ws/elsewhere", &res), websocket::error::upgrade_declined);
    EXPECT_EQ(res.result(), http::status::not_found);
  }
  EXPECT_EQ(endpoint.opened.load(), 0);
  EXPECT_EQ(endpoint.closed.load(), 0);
}

TEST(WebSocket, AuthenticatorRefusesWith401) {
  Endpoint endpoint;
  Router router = endpoint.router();
  DenyAuthenticator deny;
  RunningServer server{router, {}, &deny};
  WsClient client{server.port()};
  websocket::response_type res;
  EXPECT_EQ(client.connect("/ws/sessions/1", &res), websocket::error::upgrade_declined);
  EXPECT_EQ(res.result(), http::status::unauthorized);
  EXPECT_EQ(json::parse(res.body())["error"]["code"], "unauthorized");
  EXPECT_EQ(endpoint.opened.load(), 0);
}

TEST(WebSocket, PlainRequestToAWebSocketRouteIs426) {
  Endpoint endpoint;
  Router router = endpoint.router();
  RunningServer server{router};
  HttpClient client{server.port()};
  const auto res = client.request(http::verb::get, "/ws/sessions/1");
  EXPECT_EQ(res.result(), http::status::upgrade_required);
  EXPECT_EQ(json::parse(res.body())["error"]["code"], "upgrade_required");
}

TEST(WebSocket, ServerSideCloseFlushesQueuedFramesFirst) {
  Endpoint endpoint;
  Router router = endpoint.router();
  RunningServer server{router};
  WsClient client{server.port()};
  ASSERT_FALSE(client.connect("/ws/sessions/5"));
  std::string text;
  ASSERT_FALSE(client.read(text));  // hello
  ASSERT_FALSE(client.write("close me"));
  EXPECT_EQ(client.read(text), websocket::error::closed);
  EXPECT_TRUE(eventually([&] { return endpoint.closed.load() == 1; }));
}

TEST(WebSocket, SlowConsumerNeverBlocksThePublisherAndKeepsNonDroppableFrames) {
  Endpoint endpoint;
  Router router = endpoint.router();
  ServerConfig config;
  config.ws_send_queue_limit = 64;
  RunningServer server{router, config};
  WsClient client{server.port()};
  client.socket().set_option(net::socket_base::receive_buffer_size(4096));
  ASSERT_FALSE(client.connect("/ws/sessions/1"));
  ASSERT_TRUE(eventually([&] { return endpoint.opened.load() == 1; }));
  auto connection = endpoint.connection();
  ASSERT_TRUE(connection);

  // The client reads nothing while thousands of 8 KiB telemetry frames go out.
  const auto telemetry = std::make_shared<const std::string>(std::string(8192, 't'));
  constexpr int kFrames = 5000;
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 0; i < kFrames; ++i) endpoint.hub.publish(1, telemetry, true);
  endpoint.hub.publish(1, std::make_shared<const std::string>(R"({"type":"state"})"), false);
  const auto elapsed = std::chrono::steady_clock::now() - t0;
  EXPECT_LT(elapsed, 1000ms) << "publishing blocked";

  EXPECT_GT(connection->dropped_frames(), 0u);
  EXPECT_GT(endpoint.hub.frames_dropped(), 0u);
  EXPECT_LE(connection->dropped_frames(), static_cast<std::uint64_t>(kFrames));

  // Now the client reads: the hello, some telemetry, and the state frame, which was never
  // dropped.
  std::string text;
  int telemetry_seen = 0;
  bool state_seen = false;
  for (int i = 0; i < kFrames + 2 && !state_seen; ++i) {
    const auto ec = client.read(text);
    ASSERT_FALSE(ec) << ec.message();
    if (text == *telemetry) ++telemetry_seen;
    state_seen = text == R"({"type":"state"})";
  }
  EXPECT_TRUE(state_seen);
  EXPECT_GT(telemetry_seen, 0);
  EXPECT_EQ(static_cast<std::uint64_t>(telemetry_seen) + connection->dropped_frames(),
            static_cast<std::uint64_t>(kFrames));
}

TEST(WebSocket, NonDroppableFramesSurviveAFullQueue) {
  Endpoint endpoint;
  Router router = endpoint.router();
  ServerConfig config;
  config.ws_send_queue_limit = 4;
  RunningServer server{router, config};
  WsClient client{server.port()};
  client.socket().set_option(net::socket_base::receive_buffer_size(4096));
  ASSERT_FALSE(client.connect("/ws/sessions/2"));
  ASSERT_TRUE(eventually([&] { return endpoint.opened.load() == 1; }));
  auto connection = endpoint.connection();
  ASSERT_TRUE(connection);

  // Fill the pipe and the queue with telemetry, then interleave state frames: every state
  // frame arrives, in order, however many telemetry frames are dropped around them.
  const auto telemetry = std::make_shared<const std::string>(std::string(16384, 't'));
  for (int i = 0; i < 2000; ++i) {
    endpoint.hub.publish(2, telemetry, true);
    if (i % 100 == 0) {
      endpoint.hub.publish(
          2, std::make_shared<const std::string>("state-" + std::to_string(i / 100)), false);
    }
  }
  EXPECT_GT(connection->dropped_frames(), 0u);
  std::vector<std::string> states;
  std::string text;
  while (states.size() < 20) {
    const auto ec = client.read(text);
    ASSERT_FALSE(ec) << ec.message() << " after " << states.size() << " state frames";
    if (text.rfind("state-", 0) == 0) states.push_back(text);
  }
  for (int i = 0; i < 20; ++i)
    EXPECT_EQ(states[static_cast<std::size_t>(i)], "state-" + std::to_string(i));
}

}  // namespace
}  // namespace bead::server
