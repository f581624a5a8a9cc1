// fleet-server: the ground end of the gate link. HTTPS with mutual TLS; each aircraft's batches
// stored exactly once in the fleet's PostgreSQL database (docs/fleet.md "The gate link").
// Stateless apart from the database: run as many as the load needs, on one database.
//
//   fleet-server --db "host=/run/postgresql dbname=fleet" --listen 0.0.0.0:8443
//       --cert ground.pem --key ground.key --aircraft-ca aircraft-ca.pem
//
// Exit codes: 0 stopped by SIGTERM or SIGINT; 1 bad arguments; 2 the database or the TLS files
// not usable at start.
#include <signal.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <cstdint>
#include <iostream>
#include <mutex>
#include <string>

#include "common/files.hpp"
#include "common/service_notify.hpp"
#include "common/version.hpp"
#include "fleet/fleet_store.hpp"
#include "fleet/ground_service.hpp"
#include "fleet/https_server.hpp"

namespace {

constexpr int kExitOk = 0;
constexpr int kExitUsage = 1;
constexpr int kExitUnusable = 2;

std::mutex log_mutex;
void log_line(std::string_view line) {
  std::lock_guard lock(log_mutex);
  std::cerr << "fleet-server: " << line << "\n" << std::flush;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet-server: the ground end of the gate link (HTTPS, mutual TLS, PostgreSQL)"};
  common::add_version_flag(app, "fleet-server");
  std::string db;
  std::string listen = "127.0.0.1:8443";
  fleet::TlsFiles tls;
  std::string port_file;
  int threads = 4;
  bool insecure = false;
  app.add_option("--db", db, "libpq connection string of the fleet database")->required();
  app.add_option("--listen", listen, "ADDRESS:PORT to listen on (port 0: any free one)");
  app.add_option("--cert", tls.certificate_path, "the server's certificate (PEM)")->required();
  app.add_option("--key", tls.private_key_path, "the server's private key (PEM)")->required();
  app.add_option("--aircraft-ca", tls.peer_ca_path, "the CA of the aircraft certificates (PEM)")
      ->required();
  app.add_option("--threads", threads, "connection threads (each may hold a database connection)")
      ->check(CLI::Range(1, 64));
  app.add_option("--port-file", port_file, "write the bound port here once listening");
  app.add_flag("--insecure", insecure,
               "serve clients without a certificate and take batches for any aircraft: only to "
               "show what the checks stop");
  CLI11_PARSE(app, argc, argv);

  const auto colon = listen.rfind(':');
  std::uint16_t port = 0;
  try {
    if (colon == std::string::npos) throw std::invalid_argument("no port");
    const int p = std::stoi(listen.substr(colon + 1));
    if (p < 0 || p > 65535) throw std::out_of_range("port");
    port = static_cast<std::uint16_t>(p);
  } catch (const std::exception&) {
    std::cerr << "fleet-server: --listen '" << listen << "' is not ADDRESS:PORT\n";
    return kExitUsage;
  }

  // Migrates the database once at start, and fails fast on a wrong --db.
  auto first = fleet::FleetStore::open(db);
  if (!first.ok()) {
    log_line("database: " + first.error().message);
    return kExitUnusable;
  }
  fleet::StorePool stores(db, {});
  fleet::GroundService service(stores, {.check_identity = !insecure, .log = log_line});

  // Signals are taken by sigwait below, never by a handler on a server thread.
  sigset_t stop_signals;
  sigemptyset(&stop_signals);
  sigaddset(&stop_signals, SIGTERM);
  sigaddset(&stop_signals, SIGINT);
  pthread_sigmask(SIG_BLOCK, &stop_signals, nullptr);
  ::signal(SIGPIPE, SIG_IGN);

  fleet::HttpsServerOptions options{.bind_address = listen.substr(0, colon),
                                    .port = port,
                                    .tls = tls,
                                    .verify_client = !insecure,
                                    .threads = threads,
                                    .log = log_line};
  auto server = fleet::HttpsServer::start(
      options, [&service](const fleet::HttpsRequest& r) { return service.handle(r); });
  if (!server.ok()) {
    log_line(server.error().message);
    return kExitUnusable;
  }
  if (insecure) log_line("--insecure: client certificates and aircraft identities NOT checked");
  log_line("listening on " + options.bind_address + ":" + std::to_string((*server)->port()));
  if (!port_file.empty()) {
    if (auto e = common::write_file_atomically(port_file, std::to_string((*server)->port()))) {
      log_line(*e);
      return kExitUnusable;
    }
  }
  // Under systemd: ready once listening; a keep-alive only when a server thread still takes new
  // work, so a server whose every thread is stuck is restarted by the watchdog.
  common::ServiceNotifier notify = common::ServiceNotifier::from_environment(
      [](const std::string& error) { log_line("notify: " + error); });
  notify.ready();
  int signal_number = 0;
  if (const auto interval = notify.keepalive_interval()) {
    const auto probe = std::chrono::duration_cast<std::chrono::milliseconds>(*interval / 2);
    const auto wait_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(probe).count();
    const timespec wait{.tv_sec = static_cast<time_t>(wait_ns / 1'000'000'000),
                        .tv_nsec = static_cast<long>(wait_ns % 1'000'000'000)};
    while (signal_number <= 0) {
      if ((*server)->answers_within(probe)) notify.tick(std::chrono::steady_clock::now());
      signal_number = sigtimedwait(&stop_signals, nullptr, &wait);  // -1: time out or EINTR
    }
  } else {
    sigwait(&stop_signals, &signal_number);
  }
  notify.stopping();
  log_line("stopping on signal " + std::to_string(signal_number));
  (*server)->stop();
  return kExitOk;
}
