// A thin RAII wrapper over the SQLite C API: a Database (one connection) and its Statements.
// Values only ever reach SQL through bound parameters; SQL text is fixed at compile time and each
// text is prepared once per connection (Database::cached). Every failure comes back as a
// storage::Error whose message names SQLite's complaint, the operation and the file.
//
//   auto db = storage::Database::open("/tmp/hub.db", {.busy_timeout_ms = 2000});
//   if (!db.ok()) return db.status();
//   auto stmt = db->cached("SELECT mat_name FROM seats WHERE seat_id = ?1");
//   if (!stmt.ok()) return stmt.status();
//   (*stmt)->bind(1, "12C");
//   auto row = (*stmt)->step();                  // Result<bool>: true = a row is there
//   if (row.ok() && *row) name = (*stmt)->column_text(0);
//   // leaving scope resets the statement, so no read snapshot stays open
//
// Binding never fails on its own: SQLite only rejects a bind for a wrong index or a value beyond
// its limits, both bugs; the first such error is kept and returned by the next step().
//
// A Database is one connection for one thread at a time. A second process or thread opens its
// own Database on the same file; WAL lets one writer and any number of readers work side by side.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>

#include "storage/result.hpp"

struct sqlite3;
struct sqlite3_stmt;

namespace storage {

inline constexpr int kDefaultBusyTimeoutMs = 2000;

// What a committed transaction survives once the commit call has returned (WAL mode).
enum class Durability : std::uint8_t {
  kProcessCrash,  // synchronous=NORMAL: a kill or crash keeps it; a power cut may lose it
  kPowerLoss,     // synchronous=FULL: the WAL is fsynced at every commit
};

struct OpenOptions {
  // The hub acknowledges what it stored, so a commit must outlive a power cut.
  Durability durability = Durability::kPowerLoss;
  // How long a statement waits for another connection's write lock before kBusy.
  int busy_timeout_ms = kDefaultBusyTimeoutMs;
  // Run PRAGMA quick_check after opening (O(file size)); damage -> kCorrupt.
  bool quick_check = false;
  // A reader such as cabin-ctl: never creates, migrates or writes the file.
  bool read_only = false;
};

class Statement {
 public:
  Statement(Statement&& other) noexcept;
  Statement& operator=(Statement&& other) noexcept;
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  ~Statement();

  // Parameters are 1-based (?1, ?2, ...), as in SQLite.
  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, double value);
  Statement& bind(int index, bool value) { return bind(index, std::int64_t{value ? 1 : 0}); }
  Statement& bind(int index, std::string_view text);  // copied by SQLite (SQLITE_TRANSIENT)
  Statement& bind(int index, const char* text) { return bind(index, std::string_view(text)); }
  Statement& bind(int index, const std::string& text) {
    return bind(index, std::string_view(text));
  }
  Statement& bind_null(int index);
  template <typename T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind_null(index);
  }

  // true: a row is available through the column getters; false: the statement is done.
  Result<bool> step();
  // Steps a statement that returns no rows (INSERT, UPDATE, DDL) to completion.
  Status run();
  // Ready for new bindings and a new run; ends the statement's read snapshot.
  void reset();

  // Columns are 0-based, as in SQLite.
  bool column_is_null(int column) const;
  std::int64_t column_int64(int column) const;
  double column_double(int column) const;
  bool column_bool(int column) const { return column_int64(column) != 0; }
  std::string column_text(int column) const;
  std::optional<std::int64_t> column_optional_int64(int column) const;
  std::optional<std::string> column_optional_text(int column) const;

  std::string_view sql() const { return sql_; }

 private:
  friend class Database;
  Statement(sqlite3_stmt* stmt, std::string sql, std::string path);
  void note_bind(int rc, int index);
  Error error_from(int rc, std::string_view operation) const;

  sqlite3_stmt* stmt_ = nullptr;
  std::string sql_;
  std::string path_;  // the database file, for messages
  std::optional<Error> bind_error_;
};

// A statement from the connection's cache, reset (bindings cleared, snapshot released) when this
// goes out of scope so the next user starts clean.
class CachedStatement {
 public:
  explicit CachedStatement(Statement& stmt) : stmt_(&stmt) {}
  CachedStatement(CachedStatement&& other) noexcept : stmt_(other.stmt_) { other.stmt_ = nullptr; }
  CachedStatement& operator=(CachedStatement&&) = delete;
  CachedStatement(const CachedStatement&) = delete;
  CachedStatement& operator=(const CachedStatement&) = delete;
  ~CachedStatement() {
    if (stmt_ != nullptr) stmt_->reset();
  }
  Statement* operator->() const { return stmt_; }
  Statement& operator*() const { return *stmt_; }

 private:
  Statement* stmt_;
};

class Database {
 public:
  // Opens (read-write: creating if missing) and sets WAL, foreign_keys=ON, synchronous (FULL or
  // NORMAL: options.durability) and the busy timeout. A file that is not a database, or fails
  // quick_check, gives kCorrupt. It does not migrate: see storage/schema.hpp.
  static Result<Database> open(const std::string& path, const OpenOptions& options = {});

  Database(Database&& other) noexcept;
  Database& operator=(Database&& other) noexcept;
  Database(const Database&) = delete;
  Database& operator=(const Database&) = delete;
  ~Database();

  // The statement for this SQL text, prepared on first use and kept for the connection's life.
  Result<CachedStatement> cached(std::string_view sql);
  // A one-off statement (not cached).
  Result<Statement> prepare(std::string_view sql);
  // Runs SQL text that has no parameters and returns no rows: migrations and PRAGMAs written in
  // this code. Never for text that contains a value from outside.
  Status exec_script(std::string_view sql, std::string_view operation);

  Result<int> user_version();
  // PRAGMA cannot take a bound parameter; the number is formatted from an int, never from text.
  Status set_user_version(int version);

  std::int64_t last_insert_rowid() const;
  int changes() const;  // rows changed by the last INSERT/UPDATE/DELETE
  bool read_only() const { return options_.read_only; }
  bool in_transaction() const;

  const std::string& path() const { return path_; }
  sqlite3* handle() const { return db_; }

  // The Error for SQLite result code rc: "<operation> on <path>: <sqlite message> (<code name>)".
  Error error_from(int rc, std::string_view operation) const;

 private:
  Database(sqlite3* db, std::string path, OpenOptions options);
  void close();

  sqlite3* db_ = nullptr;
  std::string path_;
  OpenOptions options_;
  std::map<std::string, std::unique_ptr<Statement>, std::less<>> cache_;
};

// BEGIN IMMEDIATE ... COMMIT, rolled back by the destructor unless committed. IMMEDIATE takes the
// write lock up front, so a busy database shows up as kBusy at begin(), never half way through.
// Begun while a transaction is open, it is a SAVEPOINT inside it instead: its rollback undoes
// only its own changes, and its commit makes them part of the outer transaction.
class Transaction {
 public:
  static Result<Transaction> begin(Database& db);
  Transaction(Transaction&& other) noexcept
      : db_(std::exchange(other.db_, nullptr)), nested_(other.nested_) {}
  Transaction& operator=(Transaction&&) = delete;
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();

  Status commit();

 private:
  Transaction(Database* db, bool nested) : db_(db), nested_(nested) {}
  Database* db_;
  bool nested_;
};

}  // namespace storage
