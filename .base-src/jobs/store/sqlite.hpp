// A thin RAII layer over the SQLite C API: a connection that caches its prepared statements,
// and a statement with typed bind/column helpers. Errors throw SqliteError (caught by the store).
#pragma once

#include <sqlite3.h>

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace cablessail::jobs {

struct SqliteError : std::runtime_error {
  explicit SqliteError(const std::string& what, int code = SQLITE_ERROR)
      : std::runtime_error(what), code(code) {}
  int code;  // primary result code (SQLITE_FULL, SQLITE_BUSY, SQLITE_TOOBIG, ...)
  // Out of disk space: the write can succeed later, so callers keep what they meant to write.
  bool disk_full() const { return code == SQLITE_FULL; }
};

class Statement {
 public:
  explicit Statement(sqlite3_stmt* stmt, bool owned = false) : stmt_(stmt), owned_(owned) {}
  ~Statement() {
    if (owned_) {
      sqlite3_finalize(stmt_);
    } else {
      sqlite3_reset(stmt_);
    }
  }
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& Bind(int index, std::int64_t value);
  Statement& Bind(int index, int value) { return Bind(index, static_cast<std::int64_t>(value)); }
  Statement& Bind(int index, double value);
  Statement& Bind(int index, const std::string& value);
  Statement& Bind(int index, const char* value) { return Bind(index, std::string(value)); }
  Statement& Bind(int index, const std::optional<std::string>& value);
  Statement& BindNull(int index);

  // Advances; true while a row is available.
  bool Step();
  void Run() {
    while (Step()) {
    }
  }

  std::int64_t Int(int column) const { return sqlite3_column_int64(stmt_, column); }
  double Real(int column) const { return sqlite3_column_double(stmt_, column); }
  bool IsNull(int column) const { return sqlite3_column_type(stmt_, column) == SQLITE_NULL; }
  std::string Text(int column) const;
  std::optional<std::string> OptText(int column) const;

 private:
  sqlite3_stmt* stmt_;
  bool owned_ = false;
};

class Connection {
 public:
  Connection(const std::string& path, bool read_only);
  ~Connection();
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;

  void Exec(const std::string& sql);
  // A cached prepared statement, reset and with bindings cleared, ready to bind.
  Statement Prepare(const std::string& sql);
  // An uncached statement, for SQL whose shape depends on the request (search filters), so the
  // cache cannot be grown without bound by clients.
  Statement PrepareOnce(const std::string& sql);
  std::int64_t Changes() const { return sqlite3_changes64(db_); }
  sqlite3* raw() { return db_; }

 private:
  sqlite3* db_ = nullptr;
  std::map<std::string, sqlite3_stmt*> cache_;
};

}  // namespace cablessail::jobs
