#include "server/auth/audit_writer.hpp"

#include <gtest/gtest.h>

#include <thread>
#include <vector>

#include "tests/unit/db/test_support.hpp"

namespace bead::server {
namespace {

db::AuditEntry entry(int i) {
  db::AuditEntry e;
  e.username = "u" + std::to_string(i);
  e.action = "GET /api/patients";
  e.resource = "/api/patients";
  e.status = 200;
  return e;
}

TEST(AuditWriter, KeepsTheOrderFromManyThreadsAndFlushWaitsForAll) {
  db::testing::TempDir dir;
  const auto path = (dir.path() / "bead.db").string();
  auto writer = std::make_unique<AuditWriter>(std::move(*db::AccountStore::open(path)));
  std::vector<std::thread> threads;
  for (int t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < 250; ++i) writer->append(entry(t * 1000 + i));
    });
  for (auto& t : threads) t.join();
  writer->flush();
  auto reader = db::AccountStore::open(path);
  std::vector<db::AuditEntry> all;
  for (std::optional<std::int64_t> before;;) {
    auto page = reader->list_audit(1000, before);
    ASSERT_TRUE(page.ok());
    if (page->empty()) break;
    all.insert(all.end(), page->begin(), page->end());
    before = page->back().id;
  }
  EXPECT_EQ(all.size(), 1000u);
  // Per thread, the entries are in the order appended (newest first here).
  for (int t = 0; t < 4; ++t) {
    int last = 1'000'000;
    for (const auto& e : all) {
      const int n = std::stoi(e.username.substr(1));
      if (n / 1000 != t) continue;
      EXPECT_LT(n, last);
      last = n;
    }
  }
  EXPECT_EQ(writer->dropped(), 0u);
}

TEST(AuditWriter, TheDestructorWritesWhatIsQueued) {
  db::testing::TempDir dir;
  const auto path = (dir.path() / "bead.db").string();
  {
    AuditWriter writer(std::move(*db::AccountStore::open(path)));
    for (int i = 0; i < 100; ++i) writer.append(entry(i));
  }
  auto reader = db::AccountStore::open(path);
  EXPECT_EQ(reader->list_audit(1000)->size(), 100u);
}

}  // namespace
}  // namespace bead::server
