// A thin RAII adapter over libpq, PostgreSQL's C client: a Connection and the results of its
// queries. Values reach SQL only as parameters (text format); each SQL text is prepared once per
// connection (Connection::run with a constant text). Every failure comes back as a fleet::Error
// whose message names the operation, the server (host, port, database; never a password) and
// the server's own words with its SQLSTATE.
//
//   auto db = fleet::pg::Connection::connect("host=/tmp/pg port=5432 dbname=fleet user=fleet");
//   if (!db.ok()) return db.status();                  // kUnreachable, kRefused, ...
//   auto rows = db->run("SELECT count(*) FROM aircraft WHERE aircraft_id = $1", {"C-GSEA"});
//   if (rows.ok()) count = rows->int64(0, 0);
//
// Why not libpqxx: Debian 12 ships its 6.4 line, no longer the maintained one, and it reports
// every failure as an exception, which this layer would catch and turn back into values at every
// call (docs/dependencies.md). A Connection is for one thread at a time.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "fleet/result.hpp"

struct pg_conn;
struct pg_result;

namespace fleet::pg {

// A parameter in text format; nullopt is SQL NULL.
using Param = std::optional<std::string>;
std::string param(std::int64_t value);

class QueryResult {
 public:
  QueryResult(QueryResult&& other) noexcept;
  QueryResult& operator=(QueryResult&& other) noexcept;
  QueryResult(const QueryResult&) = delete;
  QueryResult& operator=(const QueryResult&) = delete;
  ~QueryResult();

  int rows() const;
  int columns() const;
  bool is_null(int row, int column) const;
  std::string text(int row, int column) const;    // "" for NULL
  std::int64_t int64(int row, int column) const;  // 0 for NULL or not a number
  double float64(int row, int column) const;
  bool boolean(int row, int column) const;  // PostgreSQL's text form: "t" / "f"
  std::optional<std::string> optional_text(int row, int column) const;

 private:
  friend class Connection;
  explicit QueryResult(pg_result* result) : result_(result) {}
  pg_result* result_ = nullptr;
};

class Connection {
 public:
  // connect_timeout_s bounds the wait for a server that does not answer (libpq's own
  // connect_timeout, unless conninfo sets one). kUnreachable: no server there or it is starting
  // or stopping; kRefused: a server that said no (authentication, no such database);
  // kInvalidArgument: conninfo does not parse.
  static Result<Connection> connect(const std::string& conninfo, int connect_timeout_s = 5);

  Connection(Connection&& other) noexcept;
  Connection& operator=(Connection&& other) noexcept;
  Connection(const Connection&) = delete;
  Connection& operator=(const Connection&) = delete;
  ~Connection();

  // Runs a constant SQL text with parameters; prepared on first use on this connection.
  Result<QueryResult> run(std::string_view sql, const std::vector<Param>& params = {});
  Result<QueryResult> run(std::string_view sql, std::initializer_list<Param> params) {
    return run(sql, std::vector<Param>(params));
  }
  // Runs SQL text without parameters, possibly several statements (migrations, BEGIN): not
  // prepared. Never for text that contains a value from outside. Returns the last command's tag
  // ("COMMIT", or "ROLLBACK" for a COMMIT of a failed transaction).
  Result<std::string> exec(std::string_view sql, std::string_view operation);

  // "host=... port=... dbname=... user=...": where this connection goes, for messages.
  const std::string& where() const { return where_; }
  bool lost() const;  // the server closed the connection or the network failed

 private:
  Connection(pg_conn* conn, std::string where) : conn_(conn), where_(std::move(where)) {}
  Error error_from(pg_result* result, std::string_view operation) const;
  void close();

  pg_conn* conn_ = nullptr;
  std::string where_;
  std::map<std::string, std::string, std::less<>> prepared_;  // SQL text -> statement name
};

// A transaction on one connection: BEGIN at the given isolation, ROLLBACK in the destructor
// unless committed.
class Transaction {
 public:
  static Result<Transaction> begin(Connection& db, std::string_view isolation = "READ COMMITTED");
  Transaction(Transaction&& other) noexcept : db_(std::exchange(other.db_, nullptr)) {}
  Transaction& operator=(Transaction&&) = delete;
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  ~Transaction();

  Status commit();

 private:
  explicit Transaction(Connection* db) : db_(db) {}
  Connection* db_;
};

}  // namespace fleet::pg
