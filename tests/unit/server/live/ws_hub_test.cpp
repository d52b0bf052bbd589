#include "server/live/ws_hub.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace bead::server {
namespace {

class FakeConnection final : public WsConnection {
 public:
  void send(std::shared_ptr<const std::string> text, bool droppable) override {
    frames.push_back(*text);
    flags.push_back(droppable);
    counters_->sent.fetch_add(1);
    if (droppable && drop_all) counters_->dropped.fetch_add(1);
  }
  void close() override {}
  std::uint64_t sent_frames() const override { return counters_->sent.load(); }
  std::uint64_t dropped_frames() const override { return counters_->dropped.load(); }
  std::shared_ptr<const WsFrameCounters> counters() const override { return counters_; }
  const RouteParams& params() const override { return params_; }
  const std::optional<Principal>& principal() const override { return principal_; }
  const std::string& remote_address() const override { return remote_; }
  ~FakeConnection() override { counters_->finished.store(true); }

  std::vector<std::string> frames;
  std::vector<bool> flags;
  bool drop_all = false;

 private:
  std::shared_ptr<WsFrameCounters> counters_ = std::make_shared<WsFrameCounters>();
  RouteParams params_;
  std::optional<Principal> principal_;
  std::string remote_;
};

std::shared_ptr<const std::string> frame(std::string s) {
  return std::make_shared<const std::string>(std::move(s));
}

TEST(WsHub, PublishesToTheTopicsSubscribers) {
  WsHub hub;
  auto a = std::make_shared<FakeConnection>();
  auto b = std::make_shared<FakeConnection>();
  hub.subscribe(1, a);
  hub.subscribe(1, a);  // no duplicate
  hub.subscribe(2, b);
  EXPECT_EQ(hub.subscriber_count(1), 1u);
  EXPECT_EQ(hub.publish(1, frame("x"), true), 1u);
  EXPECT_EQ(hub.publish(2, frame("y"), false), 1u);
  EXPECT_EQ(hub.publish(3, frame("z"), false), 0u);
  EXPECT_EQ(a->frames, std::vector<std::string>{"x"});
  EXPECT_EQ(a->flags, std::vector<bool>{true});
  EXPECT_EQ(b->frames, std::vector<std::string>{"y"});
  EXPECT_EQ(b->flags, std::vector<bool>{false});
}

TEST(WsHub, UnsubscribeAndExpiry) {
  WsHub hub;
  auto a = std::make_shared<FakeConnection>();
  auto b = std::make_shared<FakeConnection>();
  hub.subscribe(1, a);
  hub.subscribe(2, a);
  hub.subscribe(1, b);
  hub.unsubscribe(1, *a);
  EXPECT_EQ(hub.subscriber_count(1), 1u);
  EXPECT_EQ(hub.subscriber_count(2), 1u);
  hub.unsubscribe_all(*a);
  EXPECT_EQ(hub.subscriber_count(2), 0u);
  b.reset();  // a connection that went away is pruned
  EXPECT_EQ(hub.subscriber_count(1), 0u);
  EXPECT_EQ(hub.publish(1, frame("x"), false), 0u);
}

TEST(WsHub, TotalsIncludeEndedConnections) {
  WsHub hub;
  auto a = std::make_shared<FakeConnection>();
  auto b = std::make_shared<FakeConnection>();
  b->drop_all = true;
  hub.subscribe(1, a);
  hub.subscribe(1, b);
  for (int i = 0; i < 3; ++i) hub.publish(1, frame("t"), true);
  EXPECT_EQ(hub.frames_sent(), 6u);
  EXPECT_EQ(hub.frames_dropped(), 3u);
  b.reset();
  hub.publish(1, frame("s"), false);
  EXPECT_EQ(hub.frames_sent(), 7u);
  EXPECT_EQ(hub.frames_dropped(), 3u);
}

}  // namespace
}  // namespace bead::server
