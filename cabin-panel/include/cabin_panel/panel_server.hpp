// The cabin-panel process's server: HTTPS (Boost.Beast over OpenSSL) serving the static page and
// the JSON API, a live stream of the cabin (server-sent events), logins, sessions and CSRF
// checks, and the hub's control socket behind it: polled for `status`, asked for the actions;
// with dds_enabled, the seats' own pressure maps and comfort figures from the cabin network
// (panel_dds.hpp) in the seat detail and, for a live client watching that seat, its stream.
// docs/cabin-panel.md.
//
// Threads: one runs the io_context and owns every piece of state (sessions, alarms, the view);
// one polls the hub; Fast DDS's deliver the seats' samples into a locked store and wake the
// first; two others run what may take long (a password hash, an action the hub takes
// up to 5 s to answer) and post their results back. Nothing waits on a browser: each live
// client has a bounded queue, and one that falls behind or stops reading is dropped.
//
//   cabin_panel::PanelServer server(options, log);   // throws std::runtime_error
//   server.port();                                   // the bound port (options.port 0: any)
//   server.run();                                    // until stop() or SIGINT/SIGTERM
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "cabin_panel/panel_log.hpp"
#include "cabin_panel/rate_limiter.hpp"
#include "cabin_panel/sessions.hpp"
#include "proto/discovery.hpp"

namespace cabin_panel {

struct PanelOptions {
  std::string address = "0.0.0.0";
  std::uint16_t port = 8443;
  std::string cert_file;       // PEM chain, the server's first
  std::string key_file;        // PEM private key
  std::string accounts_file;   // cabin-panel add-user
  std::string control_socket;  // the hub's
  std::string web_dir;         // index.html, app.js, style.css
  std::string seat_map_file;   // the hub's seat map; empty: the seats the hub reports
  std::string layout;          // "ABC-DEF"; empty: from the letters in use
  std::string db;              // the hub's database, read-only, for maintenance; empty: none
  // The panel's reader of the seats' maps and comfort figures on the cabin network (panel_dds.hpp):
  // off unless dds_enabled; dds_security_dir the crew node directory (empty: no DDS Security).
  bool dds_enabled = false;
  int dds_domain = 0;
  bool dds_cabin_network = false;  // false: the loopback profile
  std::string dds_profiles_file;
  std::string dds_security_dir;
  proto::Discovery dds_discovery;  // simple, or a listed node of a hub_peers cabin
  std::int64_t poll_ms = 500;
  std::int64_t action_timeout_ms = 5000;
  std::size_t max_connections = 128;
  std::size_t max_event_clients = 64;
  std::size_t client_queue_events = 32;  // a live client this far behind is dropped
  std::int64_t client_write_timeout_ms = 10'000;
  RateLimit rate_limit{};
  SessionLimits session_limits{};
};

class PanelServer {
 public:
  PanelServer(PanelOptions options, PanelLog& log);
  ~PanelServer();
  PanelServer(const PanelServer&) = delete;
  PanelServer& operator=(const PanelServer&) = delete;

  std::uint16_t port() const;
  void run();
  void stop();  // from any thread

 private:
  friend class HttpSession;  // one connection (panel_server.cpp)
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace cabin_panel
