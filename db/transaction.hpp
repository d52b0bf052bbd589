#pragma once

// RAII transaction: rolls back in the destructor unless commit() succeeded.

#include "db/connection.hpp"
#include "engine/core/result.hpp"

namespace bead::db {

class Transaction {
 public:
  enum class Mode {
    deferred,   // BEGIN: takes the write lock at the first write (read-only use)
    immediate,  // BEGIN IMMEDIATE: takes the write lock now (use for every write transaction,
                // so a busy database is waited for at BEGIN instead of failing mid-way)
  };

  static engine::Result<Transaction> begin(Connection& connection, Mode mode = Mode::immediate);

  Transaction(Transaction&& other) noexcept;
  Transaction& operator=(Transaction&&) = delete;
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();

  engine::Status commit();
  void rollback();
  bool active() const { return connection_ != nullptr; }

 private:
  explicit Transaction(Connection& connection) : connection_(&connection) {}

  Connection* connection_ = nullptr;
};

}  // namespace bead::db
