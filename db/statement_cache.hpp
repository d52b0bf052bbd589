#pragma once

// The prepared statements a Connection keeps for reuse (issue 10: every request prepared its
// SELECTs afresh, ~10 us each). A Statement prepared through the connection goes back here when
// it is destroyed (reset, bindings cleared) instead of being finalized, and the next prepare()
// of the same SQL text takes it again; a statement in use is never handed out twice, so nested
// queries of the same text each get their own. Bounded (kMaxIdle idle statements; beyond that
// they are finalized). After close() (the connection closing) statements given back are
// finalized. Thread-safe, though a connection is used by one thread at a time.

#include <sqlite3.h>

#include <cstddef>
#include <mutex>
#include <string>
#include <string_view>
#include <unordered_map>

namespace bead::db {

class StatementCache {
 public:
  static constexpr std::size_t kMaxIdle = 128;

  StatementCache() = default;
  ~StatementCache();
  StatementCache(const StatementCache&) = delete;
  StatementCache& operator=(const StatementCache&) = delete;

  // An idle statement prepared from exactly `sql`, or null.
  sqlite3_stmt* take(std::string_view sql);
  // Resets the statement and keeps it (or finalizes it: closed, full).
  void give_back(sqlite3_stmt* stmt);
  // Finalizes the idle statements; later give_backs finalize theirs.
  void close();
  std::size_t idle() const;

 private:
  mutable std::mutex mutex_;
  std::unordered_multimap<std::string, sqlite3_stmt*> idle_;
  bool closed_ = false;
};

}  // namespace bead::db
