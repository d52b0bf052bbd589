#include "db/backup.hpp"

#include <fcntl.h>
#include <sqlite3.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <system_error>
#include <thread>

#include "db/connection.hpp"
#include "db/database.hpp"
#include "db/integrity.hpp"
#include "db/migrations.hpp"
#include "db/transaction.hpp"

namespace bead::db {

using engine::Error;
using engine::Result;
using engine::Status;

namespace {

namespace fs = std::filesystem;

// Removes the temporary copy (and any journal SQLite left beside it) unless released.
class TemporaryFile {
 public:
  explicit TemporaryFile(std::string path) : path_(std::move(path)) {}
  ~TemporaryFile() {
    if (path_.empty()) return;
    std::error_code ignored;
    for (const char* suffix : {"", "-journal", "-wal", "-shm"}) fs::remove(path_ + suffix, ignored);
  }
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

  const std::string& path() const { return path_; }
  void release() { path_.clear(); }

 private:
  std::string path_;
};

Status sync_path(const std::string& path, bool directory) {
  const int fd = ::open(path.c_str(), O_RDONLY | (directory ? O_DIRECTORY : 0));
  if (fd < 0) {
    return Error{engine::ErrorCode::db_error,
                 "cannot open '" + path +
                     "' to sync it: " + std::error_code(errno, std::generic_category()).message(),
                 ""};
  }
  const int rc = ::fsync(fd);
  const int saved = errno;
  ::close(fd);
  if (rc != 0) {
    return Error{
        engine::ErrorCode::db_error,
        "cannot sync '" + path + "': " + std::error_code(saved, std::generic_category()).message(),
        ""};
  }
  return engine::Ok{};
}

// Renames `from` onto `to`; without `overwrite` atomically refuses a `to` that appeared since
// check_destination (RENAME_NOREPLACE, where the file system has it).
Status move_into_place(const std::string& from, const std::string& to, bool overwrite) {
  if (!overwrite) {
    if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0)
      return engine::Ok{};
    if (errno == EEXIST) {
      return Error{engine::ErrorCode::output_exists,
                   "'" + to +
                       "' appeared while the backup ran and was left unchanged; choose "
                       "another file, or replace it with --force",
                   "out"};
    }
    if (errno != EINVAL && errno != ENOSYS) {
      return Error{engine::ErrorCode::db_error,
                   "cannot rename '" + from + "' to '" + to +
                       "': " + std::error_code(errno, std::generic_category()).message(),
                   "out"};
    }
  }
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) {
    return Error{engine::ErrorCode::db_error,
                 "cannot rename '" + from + "' to '" + to + "': " + ec.message(), "out"};
  }
  return engine::Ok{};
}

Status check_destination(const std::string& source, const std::string& destination,
                         bool overwrite) {
  if (destination.empty()) return engine::invalid("out", "the backup file is missing");
  std::error_code ec;
  const fs::path out(destination);
  if (fs::exists(out, ec)) {
    if (fs::is_directory(out, ec)) {
      return engine::invalid("out", "'" + destination +
                                        "' is a directory; pass the path of the backup file "
                                        "to write");
    }
    if (fs::equivalent(fs::path(source), out, ec)) {
      return engine::invalid("out", "'" + destination +
                                        "' is the database being backed up; choose another "
                                        "file");
    }
    if (!overwrite) {
      return Error{engine::ErrorCode::output_exists,
                   "'" + destination +
                       "' already exists and was left unchanged; choose another file, or "
                       "replace it with --force",
                   "out"};
    }
    if (fs::exists(destination + "-wal", ec)) {
      return Error{engine::ErrorCode::output_in_use,
                   "'" + destination +
                       "-wal' exists: the file may be open in a running bead serve, or was not "
                       "closed cleanly; stop that server or choose another file (nothing was "
                       "changed)",
                   "out"};
    }
  }
  const fs::path dir = out.has_parent_path() ? out.parent_path() : fs::path(".");
  if (!fs::is_directory(dir, ec)) {
    return Error{engine::ErrorCode::db_cannot_open,
                 "the directory '" + dir.string() + "' of the backup file '" + destination +
                     "' does not exist; create it first",
                 "out"};
  }
  return engine::Ok{};
}

// Copies the source (inside its open read transaction) into `dest`, page run by page run.
Status copy_pages(Connection& src, Connection& dest, const BackupOptions& options,
                  BackupSummary& summary) {
  sqlite3_backup* backup = sqlite3_backup_init(dest.handle(), "main", src.handle(), "main");
  if (backup == nullptr) {
    return sqlite_error(dest.handle(), sqlite3_errcode(dest.handle()), "starting the backup");
  }
  const int pages_per_step = options.pages_per_step > 0 ? options.pages_per_step : -1;
  const auto busy_deadline =
      std::chrono::steady_clock::now() + std::chrono::milliseconds(options.busy_timeout_ms);
  int rc = SQLITE_OK;
  for (;;) {
    rc = sqlite3_backup_step(backup, pages_per_step);
    ++summary.steps;
    if (rc == SQLITE_DONE) break;
    const bool busy = rc == SQLITE_BUSY || rc == SQLITE_LOCKED;
    if (rc != SQLITE_OK && !busy) break;
    if (busy && std::chrono::steady_clock::now() > busy_deadline) break;
    if (options.pause_ms > 0)
      std::this_thread::sleep_for(std::chrono::milliseconds(options.pause_ms));
  }
  summary.pages = sqlite3_backup_pagecount(backup);
  const int finished = sqlite3_backup_finish(backup);
  if (rc != SQLITE_DONE) return sqlite_error(dest.handle(), rc, "copying the database");
  if (finished != SQLITE_OK) return sqlite_error(dest.handle(), finished, "finishing the backup");
  return engine::Ok{};
}

}  // namespace

Result<BackupSummary> backup_database(const std::string& source, const std::string& destination,
                                      const BackupOptions& options) {
  const auto started = std::chrono::steady_clock::now();
  BackupSummary summary;
  if (auto ok = check_destination(source, destination, options.overwrite); !ok) return ok.error();

  auto src = open_read_only(source, options.busy_timeout_ms);
  if (!src) return src.error();
  // The snapshot: one read transaction from here to the end of the copy.
  auto snapshot = Transaction::begin(*src, Transaction::Mode::deferred);
  if (!snapshot) return snapshot.error();
  auto version = schema_version(*src);  // the first read starts the read transaction
  if (!version) return version.error();
  summary.schema_version = *version;

  TemporaryFile tmp(destination + ".partial-" + std::to_string(::getpid()));
  {
    std::error_code ignored;
    fs::remove(tmp.path(), ignored);  // a leftover of an earlier run with the same pid
  }
  auto dest = Connection::open(tmp.path(),
                               SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE | SQLITE_OPEN_NOMUTEX);
  if (!dest) {
    Error error = dest.error();
    error.field = "out";
    return error;
  }
  if (auto copied = copy_pages(*src, *dest, options, summary); !copied) return copied.error();
  snapshot->rollback();
  src->close();

  // One self-contained file: no -wal beside it, whatever the source's journal mode.
  auto mode = dest->exec("PRAGMA journal_mode = DELETE", "switching the copy to a journal file");
  if (!mode) return mode.error();
  if (auto bead = check_bead_file(*dest, tmp.path(), false); !bead) {
    return Error{engine::ErrorCode::db_corrupt,
                 "the copy does not read as a Bead database: " + bead.error().message, ""};
  }
  auto report = check_integrity(*dest);
  if (!report) return report.error();
  if (!report->ok()) {
    return Error{engine::ErrorCode::db_corrupt,
                 "the copy of '" + source + "' failed its integrity check (" +
                     report->problems.front() +
                     "); the source may be damaged: run bead check --db on it",
                 ""};
  }
  if (report->schema_version != summary.schema_version) {
    return Error{engine::ErrorCode::db_corrupt,
                 "the copy has schema version " + std::to_string(report->schema_version) +
                     ", the source " + std::to_string(summary.schema_version),
                 ""};
  }
  dest->close();

  if (auto synced = sync_path(tmp.path(), false); !synced) return synced.error();
  if (auto renamed = move_into_place(tmp.path(), destination, options.overwrite); !renamed)
    return renamed.error();
  tmp.release();
  std::error_code ec;
  const fs::path out(destination);
  if (auto synced = sync_path(out.has_parent_path() ? out.parent_path().string() : ".", true);
      !synced)
    return synced.error();
  summary.bytes = static_cast<std::int64_t>(fs::file_size(out, ec));
  summary.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return summary;
}

}  // namespace bead::db
