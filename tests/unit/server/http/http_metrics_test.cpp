#include "server/http/http_metrics.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

namespace bead::server {
namespace {

TEST(HttpMetrics, CountsByMethodRouteAndStatusSorted) {
  HttpMetrics m;
  m.record("GET", "/api/patients/{id}", 200);
  m.record("GET", "/api/patients/{id}", 200);
  m.record("GET", "/api/patients/{id}", 404);
  m.record("POST", "/api/sessions/{id}/estop", 200);
  m.record("GET", "static", 200);
  const auto rows = m.rows();
  ASSERT_EQ(rows.size(), 4u);
  EXPECT_EQ(rows[0].route, "/api/patients/{id}");
  EXPECT_EQ(rows[0].status, 200);
  EXPECT_EQ(rows[0].count, 2u);
  EXPECT_EQ(rows[1].status, 404);
  EXPECT_EQ(rows[2].route, "static");
  EXPECT_EQ(rows[3].method, "POST");
}

TEST(HttpMetrics, IsSafeFromManyThreads) {
  HttpMetrics m;
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&] {
      for (int i = 0; i < 1000; ++i) m.record("GET", "/healthz", 200);
    });
  for (auto& t : threads) t.join();
  ASSERT_EQ(m.rows().size(), 1u);
  EXPECT_EQ(m.rows()[0].count, 4000u);
}

}  // namespace
}  // namespace bead::server
