#include "db/transaction.hpp"

#include <utility>

namespace bead::db {

using engine::Result;
using engine::Status;

Result<Transaction> Transaction::begin(Connection& connection, Mode mode) {
  auto status = connection.exec(mode == Mode::immediate ? "BEGIN IMMEDIATE" : "BEGIN",
                                "starting a transaction");
  if (!status) return status.error();
  return Transaction(connection);
}

Transaction::Transaction(Transaction&& other) noexcept
    : connection_(std::exchange(other.connection_, nullptr)) {}

Transaction::~Transaction() {
  rollback();
}

Status Transaction::commit() {
  if (connection_ == nullptr)
    return engine::Error{engine::ErrorCode::db_error, "no transaction to commit", ""};
  auto status = connection_->exec("COMMIT", "committing a transaction");
  if (!status) {
    // A failed COMMIT may leave the transaction open (e.g. SQLITE_BUSY); end it.
    rollback();
    return status;
  }
  connection_ = nullptr;
  return status;
}

void Transaction::rollback() {
  if (connection_ == nullptr) return;
  if (sqlite3_get_autocommit(connection_->handle()) == 0) {
    (void)connection_->exec("ROLLBACK", "rolling back a transaction");
  }
  connection_ = nullptr;
}

}  // namespace bead::db
