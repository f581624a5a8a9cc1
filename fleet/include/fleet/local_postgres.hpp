// A throwaway PostgreSQL server for the tests and benchmarks (and later fleet-sim): initdb into a
// fresh directory under /tmp, postgres listening on a private Unix socket in that directory and
// on a free loopback port, stopped by its PID and the directory removed when this goes away.
//
//   auto server = fleet::LocalPostgres::start();
//   if (!server.ok()) FAIL() << server.error().message;
//   (void)server->create_database("t1");
//   auto store = fleet::FleetStore::open(server->conninfo("t1"));
//
// As root (CI, this project's machines) initdb refuses to run, so both programs run as the
// unprivileged user nobody through setpriv(1) (util-linux, on every Debian), which execs in
// place: the PID spawned is the server's own. Any other user runs them as itself.
#pragma once

#include <sys/types.h>

#include <chrono>
#include <string>
#include <string_view>

#include "fleet/result.hpp"

namespace fleet {

struct LocalPostgresOptions {
  std::string bin_dir = "/usr/lib/postgresql/15/bin";  // initdb and postgres
  // false: fsync and synchronous commit off (tests: nothing here must survive a power cut).
  // true: the server's defaults, for benchmarks that should pay what production pays.
  bool durable = false;
  std::chrono::milliseconds start_timeout{30000};  // initdb plus the server's start
  std::chrono::milliseconds stop_timeout{10000};   // fast shutdown, then SIGKILL
};

class LocalPostgres {
 public:
  static Result<LocalPostgres> start(const LocalPostgresOptions& options = {});

  LocalPostgres(LocalPostgres&& other) noexcept;
  LocalPostgres& operator=(LocalPostgres&&) = delete;
  LocalPostgres(const LocalPostgres&) = delete;
  LocalPostgres& operator=(const LocalPostgres&) = delete;
  ~LocalPostgres();

  // Over the Unix socket (the default for tests) or over TCP on the loopback port.
  std::string conninfo(std::string_view dbname = "postgres") const;
  std::string tcp_conninfo(std::string_view dbname = "postgres") const;
  Status create_database(std::string_view name);  // [a-z0-9_]{1,63}

  int port() const { return port_; }
  pid_t pid() const { return pid_; }
  const std::string& directory() const { return dir_; }
  std::string log() const;  // the server's log so far, for a failing test

  // SIGINT (fast shutdown), waits up to stop_timeout, then SIGKILL; removes the directory.
  void stop();

 private:
  LocalPostgres(std::string dir, LocalPostgresOptions options)
      : dir_(std::move(dir)), options_(std::move(options)) {}
  Status init();
  Status launch();

  std::string dir_;
  LocalPostgresOptions options_;
  int port_ = 0;
  pid_t pid_ = -1;
};

}  // namespace fleet
