// The per-client connection cap: the counter (server/http/connection_limit) and the Listener's use
// of it over real connections, HTTP and WebSocket.
#include "server/http/connection_limit.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <memory>
#include <thread>
#include <vector>

#include "server/http/http_metrics.hpp"
#include "tests/unit/server/test_client.hpp"

namespace bead::server {
namespace {

using namespace test;
using boost::asio::ip::make_address;

TEST(ConnectionLimit, RefusesTheConnectionBeyondTheCapAndCountsIt) {
  ConnectionLimit limit{2};
  const auto a = make_address("10.0.0.1");
  auto first = limit.acquire(a);
  auto second = limit.acquire(a);
  ASSERT_TRUE(first && second);
  EXPECT_EQ(limit.open(a), 2u);
  EXPECT_FALSE(limit.acquire(a));
  EXPECT_FALSE(limit.acquire(a));
  EXPECT_EQ(limit.refused(), 2u);
  EXPECT_EQ(limit.open(a), 2u);

  // Another address has its own count.
  const auto b = make_address("::1");
  auto other = limit.acquire(b);
  EXPECT_TRUE(other);
  EXPECT_EQ(limit.open(b), 1u);

  first.reset();  // the connection ended
  EXPECT_EQ(limit.open(a), 1u);
  EXPECT_TRUE(limit.acquire(a)) << "a place was given back";
  EXPECT_EQ(limit.open(a), 1u) << "and the temporary slot gave it back again";
}

TEST(ConnectionLimit, ASlotMovesWithItsConnectionAndGivesBackOnce) {
  ConnectionLimit limit{1};
  const auto a = make_address("127.0.0.1");
  auto slot = limit.acquire(a);
  ASSERT_TRUE(slot);
  ConnectionSlot moved = *std::move(slot);
  slot.reset();  // the moved-from slot holds nothing
  EXPECT_EQ(limit.open(a), 1u);
  ConnectionSlot again;
  again = std::move(moved);
  EXPECT_EQ(limit.open(a), 1u);
  again.reset();
  again.reset();
  EXPECT_EQ(limit.open(a), 0u);
  EXPECT_TRUE(limit.acquire(a));
}

TEST(ConnectionLimit, ASlotMayOutliveTheLimit) {
  std::optional<ConnectionSlot> slot;
  {
    ConnectionLimit limit{1};
    slot = limit.acquire(make_address("127.0.0.1"));
  }
  slot.reset();  // no crash, no leak (ASan)
}

TEST(ConnectionLimit, ZeroMeansNoLimit) {
  ConnectionLimit limit{0};
  std::vector<ConnectionSlot> slots;
  for (int i = 0; i < 1000; ++i) slots.push_back(*limit.acquire(make_address("127.0.0.1")));
  EXPECT_EQ(limit.open(make_address("127.0.0.1")), 1000u);
  EXPECT_EQ(limit.refused(), 0u);
}

TEST(ConnectionLimit, ConcurrentConnectionsNeverExceedTheCap) {
  ConnectionLimit limit{5};
  const auto a = make_address("192.0.2.7");
  std::atomic<int> held{0};
  std::atomic<int> most{0};
  std::vector<std::thread> threads;
  for (int t = 0; t < 8; ++t) {
    threads.emplace_back([&] {
      for (int i = 0; i < 2000; ++i) {
        auto slot = limit.acquire(a);
        if (!slot) continue;
        const int now = ++held;
        int seen = most.load();
        while (now > seen && !most.compare_exchange_weak(seen, now)) {
        }
        --held;
      }
    });
  }
  for (auto& t : threads) t.join();
  EXPECT_LE(most.load(), 5);
  EXPECT_EQ(limit.open(a), 0u);
}

// --- the Listener ----------------------------------------------------------------------------

class ConnectionCap : public ::testing::Test {
 protected:
  void SetUp() override {
    router_.add(http::verb::get, "/healthz",
                [](const RequestContext&) { return json_response(http::status::ok, {}); });
    WsHandlers ws;
    ws.on_open = [](std::shared_ptr<WsConnection> c, const RouteParams&) { c->send_text("hello"); };
    ws.on_close = [this](std::shared_ptr<WsConnection>) { ++ws_closed_; };
    router_.add_websocket("/ws/sessions/{id}", std::move(ws));
  }

  ServerConfig config(std::size_t cap) {
    ServerConfig c;
    c.max_connections_per_client = cap;
    c.metrics = &metrics_;
    return c;
  }

  // A new connection that is answered (true) or closed unanswered (false).
  static bool answered(std::uint16_t port) {
    HttpClient client{port};
    if (client.connect()) return false;
    http::request<http::string_body> req{http::verb::get, "/healthz", 11};
    ClientResponse res;
    return !client.send(std::move(req), res) && res.result() == http::status::ok;
  }

  Router router_;
  HttpMetrics metrics_;
  std::atomic<int> ws_closed_{0};
};

TEST_F(ConnectionCap, AConnectionBeyondTheCapIsClosedAtOnceAndCounted) {
  RunningServer server{router_, config(2)};
  HttpClient one{server.port()};
  HttpClient two{server.port()};
  EXPECT_EQ(one.request(http::verb::get, "/healthz").result(), http::status::ok);
  EXPECT_EQ(two.request(http::verb::get, "/healthz").result(), http::status::ok);

  HttpClient three{server.port()};
  ASSERT_FALSE(three.connect()) << "the kernel accepts; the server then closes";
  EXPECT_TRUE(three.closed_by_server());
  EXPECT_EQ(metrics_.connections_refused(), 1u);

  // The two open ones go on being answered (keep-alive).
  EXPECT_EQ(one.request(http::verb::get, "/healthz").result(), http::status::ok);
  EXPECT_EQ(two.request(http::verb::get, "/healthz").result(), http::status::ok);
  EXPECT_FALSE(answered(server.port()));
  EXPECT_EQ(metrics_.connections_refused(), 2u);
}

TEST_F(ConnectionCap, TheCountDropsWhenAConnectionEnds) {
  RunningServer server{router_, config(1)};
  {
    HttpClient only{server.port()};
    EXPECT_EQ(only.request(http::verb::get, "/healthz").result(), http::status::ok);
    EXPECT_FALSE(answered(server.port()));
  }
  EXPECT_TRUE(eventually([&] { return answered(server.port()); }));
  // A connection the server closes (Connection: close) gives its place back too: one after
  // the other, each is let in once the server has seen the one before end.
  for (int i = 0; i < 5; ++i) {
    EXPECT_TRUE(eventually([&] {
      HttpClient client{server.port()};
      if (client.connect()) return false;
      if (client.write_raw("GET /healthz HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n"))
        return false;
      ClientResponse res;
      if (client.read(res)) return false;
      return res.result() == http::status::ok && client.closed_by_server();
    })) << i;
  }
}

TEST_F(ConnectionCap, AWebSocketKeepsItsConnectionsPlaceUntilItCloses) {
  RunningServer server{router_, config(2)};
  WsClient ws{server.port()};
  ASSERT_FALSE(ws.connect("/ws/sessions/1"));
  std::string text;
  ASSERT_FALSE(ws.read(text));
  EXPECT_EQ(text, "hello");
  HttpClient http_client{server.port()};
  EXPECT_EQ(http_client.request(http::verb::get, "/healthz").result(), http::status::ok);
  EXPECT_FALSE(answered(server.port())) << "the WebSocket still counts";
  const auto refused = metrics_.connections_refused();
  EXPECT_GE(refused, 1u);

  EXPECT_FALSE(ws.close());
  EXPECT_TRUE(eventually([&] { return ws_closed_.load() == 1; }));
  EXPECT_TRUE(eventually([&] { return answered(server.port()); }));
}

TEST_F(ConnectionCap, ZeroIsNoCap) {
  RunningServer server{router_, config(0)};
  std::vector<std::unique_ptr<HttpClient>> clients;
  for (int i = 0; i < 80; ++i) {
    clients.push_back(std::make_unique<HttpClient>(server.port()));
    EXPECT_EQ(clients.back()->request(http::verb::get, "/healthz").result(), http::status::ok) << i;
  }
  EXPECT_EQ(metrics_.connections_refused(), 0u);
}

TEST_F(ConnectionCap, TheDefaultIs64) {
  EXPECT_EQ(ServerConfig{}.max_connections_per_client, 64u);
  RunningServer server{router_, [] {
                         ServerConfig c;
                         return c;
                       }()};
  std::vector<std::unique_ptr<HttpClient>> clients;
  for (int i = 0; i < 64; ++i) {
    clients.push_back(std::make_unique<HttpClient>(server.port()));
    EXPECT_EQ(clients.back()->request(http::verb::get, "/healthz").result(), http::status::ok) << i;
  }
  EXPECT_FALSE(answered(server.port()));
}

}  // namespace
}  // namespace bead::server
