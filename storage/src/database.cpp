#include "storage/database.hpp"

#include <sqlite3.h>

#include <string>
#include <utility>

namespace storage {

namespace {

ErrorCode code_for(int rc) {
  switch (rc & 0xff) {
    case SQLITE_BUSY:
      return ErrorCode::kBusy;
    case SQLITE_LOCKED:
      return ErrorCode::kLocked;
    case SQLITE_CORRUPT:
    case SQLITE_NOTADB:
      return ErrorCode::kCorrupt;
    case SQLITE_CONSTRAINT:
      if (rc == SQLITE_CONSTRAINT_PRIMARYKEY || rc == SQLITE_CONSTRAINT_UNIQUE) {
        return ErrorCode::kDuplicate;
      }
      return ErrorCode::kConstraint;
    case SQLITE_IOERR:
    case SQLITE_CANTOPEN:
    case SQLITE_FULL:
    case SQLITE_READONLY:
    case SQLITE_PERM:
    case SQLITE_PROTOCOL:
      return ErrorCode::kIo;
    case SQLITE_RANGE:
    case SQLITE_TOOBIG:
    case SQLITE_MISMATCH:
      return ErrorCode::kInvalidArgument;
    default:
      return ErrorCode::kInternal;
  }
}

// "<operation> on <path>: <what SQLite says> (sqlite <rc>: <generic text>)"
Error make_error(sqlite3* db, int rc, std::string_view operation, std::string_view path) {
  std::string message(operation);
  message += " on ";
  message += path;
  message += ": ";
  const char* detail = db != nullptr ? sqlite3_errmsg(db) : nullptr;
  const char* generic = sqlite3_errstr(rc);
  message += detail != nullptr ? detail : generic;
  message += " (sqlite " + std::to_string(rc) + ": " + generic + ")";
  const ErrorCode code = code_for(rc);
  if (code == ErrorCode::kBusy) {
    message += "; another connection held the write lock past the busy timeout: retry later";
  }
  return Error{code, std::move(message)};
}

// The first line of a statement's SQL, shortened, to name it in a message.
std::string sql_excerpt(std::string_view sql) {
  constexpr std::size_t kMaxChars = 60;
  while (!sql.empty() && (sql.front() == ' ' || sql.front() == '\n')) sql.remove_prefix(1);
  std::string text(sql.substr(0, sql.find('\n')));
  if (text.size() > kMaxChars) text = text.substr(0, kMaxChars) + "...";
  return "`" + text + "`";
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Statement

Statement::Statement(sqlite3_stmt* stmt, std::string sql, std::string path)
    : stmt_(stmt), sql_(std::move(sql)), path_(std::move(path)) {}

Statement::Statement(Statement&& other) noexcept
    : stmt_(std::exchange(other.stmt_, nullptr)),
      sql_(std::move(other.sql_)),
      path_(std::move(other.path_)),
      bind_error_(std::move(other.bind_error_)) {}

Statement& Statement::operator=(Statement&& other) noexcept {
  if (this != &other) {
    sqlite3_finalize(stmt_);
    stmt_ = std::exchange(other.stmt_, nullptr);
    sql_ = std::move(other.sql_);
    path_ = std::move(other.path_);
    bind_error_ = std::move(other.bind_error_);
  }
  return *this;
}

Statement::~Statement() { sqlite3_finalize(stmt_); }

Error Statement::error_from(int rc, std::string_view operation) const {
  return make_error(sqlite3_db_handle(stmt_), rc, operation, path_);
}

void Statement::note_bind(int rc, int index) {
  if (rc == SQLITE_OK || bind_error_) return;
  bind_error_ = error_from(rc, "bind ?" + std::to_string(index) + " of " + sql_excerpt(sql_));
}

Statement& Statement::bind(int index, std::int64_t value) {
  note_bind(sqlite3_bind_int64(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind(int index, double value) {
  note_bind(sqlite3_bind_double(stmt_, index, value), index);
  return *this;
}

Statement& Statement::bind(int index, std::string_view text) {
  note_bind(
      sqlite3_bind_text64(stmt_, index, text.data(), text.size(), SQLITE_TRANSIENT, SQLITE_UTF8),
      index);
  return *this;
}

Statement& Statement::bind_null(int index) {
  note_bind(sqlite3_bind_null(stmt_, index), index);
  return *this;
}

Result<bool> Statement::step() {
  if (bind_error_) return *bind_error_;
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  Error error = error_from(rc, "step " + sql_excerpt(sql_));
  // A failed step leaves the statement needing a reset before it can run again.
  sqlite3_reset(stmt_);
  return error;
}

Status Statement::run() {
  while (true) {
    Result<bool> row = step();
    if (!row.ok()) return row.status();
    if (!*row) return {};
  }
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
  bind_error_.reset();
}

bool Statement::column_is_null(int column) const {
  return sqlite3_column_type(stmt_, column) == SQLITE_NULL;
}

std::int64_t Statement::column_int64(int column) const {
  return sqlite3_column_int64(stmt_, column);
}

double Statement::column_double(int column) const { return sqlite3_column_double(stmt_, column); }

std::string Statement::column_text(int column) const {
  const unsigned char* text = sqlite3_column_text(stmt_, column);
  if (text == nullptr) return {};
  const int bytes = sqlite3_column_bytes(stmt_, column);
  return std::string(reinterpret_cast<const char*>(text), static_cast<std::size_t>(bytes));
}

std::optional<std::int64_t> Statement::column_optional_int64(int column) const {
  if (column_is_null(column)) return std::nullopt;
  return column_int64(column);
}

std::optional<std::string> Statement::column_optional_text(int column) const {
  if (column_is_null(column)) return std::nullopt;
  return column_text(column);
}

// ---------------------------------------------------------------------------------------------
// Database

Database::Database(sqlite3* db, std::string path, OpenOptions options)
    : db_(db), path_(std::move(path)), options_(options) {}

Database::Database(Database&& other) noexcept
    : db_(std::exchange(other.db_, nullptr)),
      path_(std::move(other.path_)),
      options_(other.options_),
      cache_(std::move(other.cache_)) {}

Database& Database::operator=(Database&& other) noexcept {
  if (this != &other) {
    close();
    db_ = std::exchange(other.db_, nullptr);
    path_ = std::move(other.path_);
    options_ = other.options_;
    cache_ = std::move(other.cache_);
  }
  return *this;
}

Database::~Database() { close(); }

void Database::close() {
  cache_.clear();  // statements must be finalized before the connection closes
  if (db_ != nullptr) sqlite3_close_v2(db_);
  db_ = nullptr;
}

Error Database::error_from(int rc, std::string_view operation) const {
  return make_error(db_, rc, operation, path_);
}

Result<Database> Database::open(const std::string& path, const OpenOptions& options) {
  if (path.empty()) return Error{ErrorCode::kInvalidArgument, "open: empty database path"};
  if (options.busy_timeout_ms < 0) {
    return Error{ErrorCode::kInvalidArgument, "open " + path + ": busy_timeout_ms " +
                                                  std::to_string(options.busy_timeout_ms) +
                                                  " is negative"};
  }
  const int flags =
      (options.read_only ? SQLITE_OPEN_READONLY : (SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE)) |
      SQLITE_OPEN_EXRESCODE;
  sqlite3* raw = nullptr;
  const int rc = sqlite3_open_v2(path.c_str(), &raw, flags, nullptr);
  if (rc != SQLITE_OK) {
    Error error = make_error(raw, rc, "open", path);
    sqlite3_close_v2(raw);
    return error;
  }
  sqlite3_extended_result_codes(raw, 1);
  sqlite3_busy_timeout(raw, options.busy_timeout_ms);
  Database db(raw, path, options);

  // The first statements read the header: a file that is not a database fails here (kCorrupt).
  if (!options.read_only) {
    Result<Statement> wal = db.prepare("PRAGMA journal_mode=WAL");
    if (!wal.ok()) return wal.error();
    Result<bool> row = wal->step();
    if (!row.ok()) return row.error();
    const std::string mode = *row ? wal->column_text(0) : std::string();
    if (mode != "wal") {
      return Error{ErrorCode::kIo, "open " + path + ": journal_mode is '" + mode +
                                       "', WAL could not be enabled (a reader beside the writer "
                                       "needs it)"};
    }
  }
  const char* const pragmas = options.durability == Durability::kPowerLoss
                                  ? "PRAGMA foreign_keys=ON; PRAGMA synchronous=FULL;"
                                  : "PRAGMA foreign_keys=ON; PRAGMA synchronous=NORMAL;";
  if (Status s = db.exec_script(pragmas, "open"); !s.ok()) {
    return s.error();
  }
  {
    Result<Statement> probe = db.prepare("SELECT count(*) FROM sqlite_schema");
    if (!probe.ok()) return probe.error();
    if (Status s = probe->run(); !s.ok()) return s.error();
  }
  if (options.quick_check) {
    Result<Statement> check = db.prepare("PRAGMA quick_check(5)");
    if (!check.ok()) return check.error();
    std::string findings;
    while (true) {
      Result<bool> row = check->step();
      if (!row.ok()) return row.error();
      if (!*row) break;
      const std::string line = check->column_text(0);
      if (line == "ok") break;
      findings += (findings.empty() ? "" : "; ") + line;
    }
    if (!findings.empty()) {
      return Error{ErrorCode::kCorrupt, "quick_check on " + path + ": " + findings};
    }
  }
  return db;
}

Result<Statement> Database::prepare(std::string_view sql) {
  sqlite3_stmt* raw = nullptr;
  const int rc =
      sqlite3_prepare_v3(db_, sql.data(), static_cast<int>(sql.size()), 0, &raw, nullptr);
  if (rc != SQLITE_OK) {
    sqlite3_finalize(raw);
    return error_from(rc, "prepare " + sql_excerpt(sql));
  }
  if (raw == nullptr) {
    return Error{ErrorCode::kInternal,
                 "prepare " + sql_excerpt(sql) + " on " + path_ + ": the text holds no statement"};
  }
  return Statement(raw, std::string(sql), path_);
}

Result<CachedStatement> Database::cached(std::string_view sql) {
  auto it = cache_.find(sql);
  if (it == cache_.end()) {
    Result<Statement> stmt = prepare(sql);
    if (!stmt.ok()) return stmt.error();
    it = cache_.emplace(std::string(sql), std::make_unique<Statement>(std::move(*stmt))).first;
  } else if (sqlite3_stmt_busy(it->second->stmt_) != 0) {
    return Error{ErrorCode::kLocked, "statement " + sql_excerpt(sql) + " on " + path_ +
                                         " is still in use by its caller"};
  }
  return CachedStatement(*it->second);
}

Status Database::exec_script(std::string_view sql, std::string_view operation) {
  const std::string text(sql);
  char* message = nullptr;
  const int rc = sqlite3_exec(db_, text.c_str(), nullptr, nullptr, &message);
  if (rc == SQLITE_OK) return {};
  Error error = error_from(rc, operation);
  sqlite3_free(message);
  return error;
}

Result<int> Database::user_version() {
  Result<CachedStatement> stmt = cached("PRAGMA user_version");
  if (!stmt.ok()) return stmt.error();
  Result<bool> row = (*stmt)->step();
  if (!row.ok()) return row.error();
  return *row ? static_cast<int>((*stmt)->column_int64(0)) : 0;
}

Status Database::set_user_version(int version) {
  return exec_script("PRAGMA user_version = " + std::to_string(version),
                     "set user_version " + std::to_string(version));
}

std::int64_t Database::last_insert_rowid() const { return sqlite3_last_insert_rowid(db_); }

int Database::changes() const { return sqlite3_changes(db_); }

bool Database::in_transaction() const { return sqlite3_get_autocommit(db_) == 0; }

// ---------------------------------------------------------------------------------------------
// Transaction

namespace {

constexpr std::string_view kBegin = "BEGIN IMMEDIATE";
constexpr std::string_view kCommit = "COMMIT";
constexpr std::string_view kRollback = "ROLLBACK";
constexpr std::string_view kSavepoint = "SAVEPOINT storage_nested";
constexpr std::string_view kRelease = "RELEASE storage_nested";
constexpr std::string_view kRollbackTo = "ROLLBACK TO storage_nested";

Status run_cached(Database& db, std::string_view sql) {
  Result<CachedStatement> stmt = db.cached(sql);
  if (!stmt.ok()) return stmt.status();
  return (*stmt)->run();
}

}  // namespace

Result<Transaction> Transaction::begin(Database& db) {
  const bool nested = db.in_transaction();
  if (Status s = run_cached(db, nested ? kSavepoint : kBegin); !s.ok()) return s.error();
  return Transaction(&db, nested);
}

Status Transaction::commit() {
  if (db_ == nullptr) return Error{ErrorCode::kInternal, "commit: the transaction is over"};
  Status s = run_cached(*db_, nested_ ? kRelease : kCommit);
  if (s.ok()) db_ = nullptr;  // on failure the destructor rolls back
  return s;
}

Transaction::~Transaction() {
  if (db_ == nullptr || !db_->in_transaction()) return;  // committed, or SQLite rolled back
  if (nested_) {
    (void)run_cached(*db_, kRollbackTo);
    (void)run_cached(*db_, kRelease);
  } else {
    (void)run_cached(*db_, kRollback);
  }
}

}  // namespace storage
