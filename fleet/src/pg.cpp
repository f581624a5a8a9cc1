#include "fleet/pg.hpp"

#include <libpq-fe.h>

#include <cstdlib>
#include <utility>

namespace fleet::pg {

namespace {

// SQLSTATE classes and codes (PostgreSQL, Appendix A) that change what a caller does.
ErrorCode code_for_sqlstate(std::string_view state) {
  if (state == "40001" || state == "40P01") return ErrorCode::kRetry;  // serialization, deadlock
  if (state.substr(0, 2) == "23") return ErrorCode::kConstraint;       // integrity violation
  if (state.substr(0, 2) == "08") return ErrorCode::kUnreachable;      // connection exception
  if (state.substr(0, 2) == "57") return ErrorCode::kUnreachable;      // shutdown, crash
  if (state.substr(0, 2) == "28" || state == "3D000") return ErrorCode::kRefused;
  if (state.substr(0, 2) == "22") return ErrorCode::kInvalidArgument;  // data exception
  return ErrorCode::kInternal;
}

// The first line of a statement's SQL, shortened, to name it in a message.
std::string sql_excerpt(std::string_view sql) {
  constexpr std::size_t kMaxChars = 60;
  while (!sql.empty() && (sql.front() == ' ' || sql.front() == '\n')) sql.remove_prefix(1);
  std::string text(sql.substr(0, sql.find('\n')));
  if (text.size() > kMaxChars) text = text.substr(0, kMaxChars) + "...";
  return "`" + text + "`";
}

std::string trimmed(const char* message) {
  std::string text = message != nullptr ? message : "";
  while (!text.empty() && (text.back() == '\n' || text.back() == ' ')) text.pop_back();
  return text;
}

std::string where_of(PGconn* conn) {
  const auto field = [](const char* v) { return std::string(v != nullptr ? v : "?"); };
  return "host=" + field(PQhost(conn)) + " port=" + field(PQport(conn)) +
         " dbname=" + field(PQdb(conn)) + " user=" + field(PQuser(conn));
}

}  // namespace

std::string param(std::int64_t value) { return std::to_string(value); }

// ---------------------------------------------------------------------------------------------
// QueryResult

QueryResult::QueryResult(QueryResult&& other) noexcept
    : result_(std::exchange(other.result_, nullptr)) {}

QueryResult& QueryResult::operator=(QueryResult&& other) noexcept {
  if (this != &other) {
    PQclear(result_);
    result_ = std::exchange(other.result_, nullptr);
  }
  return *this;
}

QueryResult::~QueryResult() { PQclear(result_); }

int QueryResult::rows() const { return PQntuples(result_); }
int QueryResult::columns() const { return PQnfields(result_); }
bool QueryResult::is_null(int row, int column) const {
  return PQgetisnull(result_, row, column) != 0;
}

std::string QueryResult::text(int row, int column) const {
  const char* value = PQgetvalue(result_, row, column);
  const int length = PQgetlength(result_, row, column);
  return std::string(value, static_cast<std::size_t>(length));
}

std::int64_t QueryResult::int64(int row, int column) const {
  return std::strtoll(PQgetvalue(result_, row, column), nullptr, 10);
}

double QueryResult::float64(int row, int column) const {
  return std::strtod(PQgetvalue(result_, row, column), nullptr);
}

bool QueryResult::boolean(int row, int column) const {
  return PQgetvalue(result_, row, column)[0] == 't';
}

std::optional<std::string> QueryResult::optional_text(int row, int column) const {
  if (is_null(row, column)) return std::nullopt;
  return text(row, column);
}

// ---------------------------------------------------------------------------------------------
// Connection

Result<Connection> Connection::connect(const std::string& conninfo, int connect_timeout_s) {
  // libpq takes the last value of a repeated keyword, so the caller's own connect_timeout wins.
  const std::string full = "connect_timeout=" + std::to_string(connect_timeout_s) + " " + conninfo;
  char* parse_error = nullptr;
  PQconninfoOption* parsed = PQconninfoParse(full.c_str(), &parse_error);
  if (parsed == nullptr) {
    std::string why = trimmed(parse_error);
    PQfreemem(parse_error);
    return Error{ErrorCode::kInvalidArgument, "connect: the connection string does not parse: " +
                                                  (why.empty() ? "out of memory" : why)};
  }
  PQconninfoFree(parsed);

  PGconn* conn = PQconnectdb(full.c_str());
  if (conn == nullptr) return Error{ErrorCode::kInternal, "connect: libpq is out of memory"};
  if (PQstatus(conn) == CONNECTION_OK) {
    std::string where = where_of(conn);
    return Connection(conn, std::move(where));
  }
  const std::string where = where_of(conn);
  const std::string why = trimmed(PQerrorMessage(conn));
  PQfinish(conn);
  // Whether anything answered tells a server to wait for from one that refused this client.
  const PGPing ping = PQping(full.c_str());
  if (ping == PQPING_OK) {
    return Error{ErrorCode::kRefused,
                 "connect to " + where + ": the server refused this client: " + why};
  }
  const char* hint =
      ping == PQPING_REJECT ? "the server is starting or stopping" : "no server answered there";
  return Error{ErrorCode::kUnreachable, "connect to " + where + ": " + hint + ": " + why};
}

Connection::Connection(Connection&& other) noexcept
    : conn_(std::exchange(other.conn_, nullptr)),
      where_(std::move(other.where_)),
      prepared_(std::move(other.prepared_)) {}

Connection& Connection::operator=(Connection&& other) noexcept {
  if (this != &other) {
    close();
    conn_ = std::exchange(other.conn_, nullptr);
    where_ = std::move(other.where_);
    prepared_ = std::move(other.prepared_);
  }
  return *this;
}

Connection::~Connection() { close(); }

void Connection::close() {
  if (conn_ != nullptr) PQfinish(conn_);
  conn_ = nullptr;
}

bool Connection::lost() const { return conn_ == nullptr || PQstatus(conn_) == CONNECTION_BAD; }

Error Connection::error_from(PGresult* result, std::string_view operation) const {
  const char* state_field =
      result != nullptr ? PQresultErrorField(result, PG_DIAG_SQLSTATE) : nullptr;
  const std::string state = state_field != nullptr ? state_field : "";
  std::string why = trimmed(result != nullptr ? PQresultErrorMessage(result) : nullptr);
  if (why.empty()) why = trimmed(PQerrorMessage(conn_));
  ErrorCode code = state.empty() ? ErrorCode::kInternal : code_for_sqlstate(state);
  if (lost()) code = ErrorCode::kUnreachable;
  std::string message = std::string(operation) + " on " + where_ + ": " + why;
  if (!state.empty()) message += " (SQLSTATE " + state + ")";
  return Error{code, std::move(message)};
}

Result<QueryResult> Connection::run(std::string_view sql, const std::vector<Param>& params) {
  if (conn_ == nullptr) return Error{ErrorCode::kInternal, "run: the connection is closed"};
  auto it = prepared_.find(sql);
  if (it == prepared_.end()) {
    std::string name = "fleet_" + std::to_string(prepared_.size() + 1);
    const std::string text(sql);
    QueryResult prepared(PQprepare(conn_, name.c_str(), text.c_str(), 0, nullptr));
    if (PQresultStatus(prepared.result_) != PGRES_COMMAND_OK) {
      return error_from(prepared.result_, "prepare " + sql_excerpt(sql));
    }
    it = prepared_.emplace(text, std::move(name)).first;
  }
  std::vector<const char*> values;
  values.reserve(params.size());
  for (const Param& p : params) values.push_back(p ? p->c_str() : nullptr);
  QueryResult result(PQexecPrepared(conn_, it->second.c_str(), static_cast<int>(values.size()),
                                    values.data(), nullptr, nullptr, 0));
  const ExecStatusType status = PQresultStatus(result.result_);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    return error_from(result.result_, "run " + sql_excerpt(sql));
  }
  return result;
}

Result<std::string> Connection::exec(std::string_view sql, std::string_view operation) {
  if (conn_ == nullptr) return Error{ErrorCode::kInternal, "exec: the connection is closed"};
  const std::string text(sql);
  QueryResult result(PQexec(conn_, text.c_str()));
  const ExecStatusType status = PQresultStatus(result.result_);
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK) {
    return error_from(result.result_, operation);
  }
  return std::string(PQcmdStatus(result.result_));
}

// ---------------------------------------------------------------------------------------------
// Transaction

Result<Transaction> Transaction::begin(Connection& db, std::string_view isolation) {
  const std::string sql = "BEGIN ISOLATION LEVEL " + std::string(isolation);
  if (Result<std::string> tag = db.exec(sql, "begin"); !tag.ok()) return tag.error();
  return Transaction(&db);
}

Status Transaction::commit() {
  if (db_ == nullptr) return Error{ErrorCode::kInternal, "commit: the transaction is over"};
  Result<std::string> tag = db_->exec("COMMIT", "commit");
  Connection* db = std::exchange(db_, nullptr);  // a COMMIT that failed has rolled back
  if (!tag.ok()) return tag.status();
  // PostgreSQL answers a COMMIT of a transaction that had failed with ROLLBACK, not an error.
  if (*tag != "COMMIT") {
    return Error{ErrorCode::kInternal, "commit on " + db->where() + ": the server rolled back (" +
                                           *tag + "): a statement in it had failed"};
  }
  return {};
}

Transaction::~Transaction() {
  if (db_ != nullptr && !db_->lost()) (void)db_->exec("ROLLBACK", "rollback").ok();
}

}  // namespace fleet::pg
