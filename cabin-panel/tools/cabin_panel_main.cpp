// cabin-panel: the crew's and technicians' browser panel for the cabin (docs/cabin-panel.md).
//
//   cabin-panel serve --cert panel.crt --key panel.key --accounts /etc/smart-seat/panel-users
//       --control-socket /run/cabin-hub/cabin-hub-0.sock --seat-map /etc/smart-seat/seats.txt
//   cabin-panel add-user --accounts /etc/smart-seat/panel-users --user fa2 --role crew
//       (the password is read from stdin, one line)
//
// Exit codes: 0 stopped by SIGINT/SIGTERM (serve) or the account written (add-user); 2 bad
// arguments, or an unusable certificate, key, accounts file, seat map or web directory (the
// message names the file); 1 anything else.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "cabin_panel/accounts.hpp"
#include "cabin_panel/panel_log.hpp"
#include "cabin_panel/panel_server.hpp"
#include "cabin_panel/sessions.hpp"
#include "common/files.hpp"
#include "common/version.hpp"
#include "hub_runtime/control_socket.hpp"
#include "proto/discovery.hpp"

namespace {

constexpr int kExitFailed = 1;
constexpr int kExitUsage = 2;

int add_user(const std::string& file, const std::string& user, const std::string& role_text,
             int iterations) {
  using namespace cabin_panel;
  const std::optional<Role> role = parse_role(role_text);
  if (!role) {
    std::cerr << "cabin-panel: unknown role '" << role_text << "' (viewer, crew, maintenance)\n";
    return kExitUsage;
  }
  if (::isatty(STDIN_FILENO)) std::cerr << "password for " << user << ": ";
  std::string password;
  std::getline(std::cin, password);
  try {
    Accounts accounts;
    if (const std::optional<std::string> text = common::read_file(file)) {
      accounts = Accounts::parse(*text, file);
    }
    accounts.put(make_account(user, *role, password, openssl_random(kSaltBytes), iterations));
    if (auto error =
            common::write_file_atomically(file, accounts.serialize(), common::Sync::kYes)) {
      std::cerr << "cabin-panel: " << *error << "\n";
      return kExitFailed;
    }
  } catch (const AccountsError& e) {
    std::cerr << "cabin-panel: " << e.what() << "\n";
    return kExitUsage;
  }
  std::cout << "cabin-panel: " << user << " (" << role_text << ") written to " << file << "\n";
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cabin-panel: the cabin's browser panel over HTTPS"};
  common::add_version_flag(app, "cabin-panel");
  app.require_subcommand(1);

  cabin_panel::PanelOptions o;
  o.web_dir = CABIN_PANEL_WEB_DIR;
  int domain = 0;
  CLI::App* serve = app.add_subcommand("serve", "serve the panel");
  serve->add_option("--address", o.address, "address to listen on")->capture_default_str();
  serve->add_option("--port", o.port, "HTTPS port (0: any free one)")->capture_default_str();
  serve->add_option("--cert", o.cert_file, "the server's certificate chain (PEM)")->required();
  serve->add_option("--key", o.key_file, "the server's private key (PEM)")->required();
  serve->add_option("--accounts", o.accounts_file, "the accounts file (add-user)")->required();
  serve->add_option("--domain", domain, "the hub's DDS domain (its default socket)")
      ->check(CLI::Range(0, 232));
  serve->add_option("--control-socket", o.control_socket,
                    "the hub's control socket (default /run/cabin-hub/cabin-hub-<domain>.sock)");
  serve->add_option("--seat-map", o.seat_map_file, "the hub's seat map (default: the hub's seats)");
  serve->add_option("--layout", o.layout, "seat letters between aisles, e.g. ABC-DEF");
  serve->add_option("--db", o.db, "the hub's database, read-only, for the maintenance pages");
  std::string dds_profile = "loopback";
  bool dds_insecure = false;
  serve->add_option("--dds-security", o.dds_security_dir,
                    "read the seats' maps on the cabin network as this crew node (cabin-pki)");
  serve->add_flag("--dds-insecure", dds_insecure,
                  "read the seats' maps without DDS Security (an insecure cabin, tests)");
  serve->add_option("--dds-profile", dds_profile, "participant profile: loopback or cabin")
      ->check(CLI::IsMember({"loopback", "cabin"}))
      ->capture_default_str();
  serve->add_option("--profiles", o.dds_profiles_file, "Fast DDS XML profiles file");
  std::string discovery = "simple";
  std::string discovery_servers;
  int discovery_entry = -1;
  serve
      ->add_option("--discovery", discovery,
                   "simple, or hub_peers: the panel is one of the hub's listed nodes, which every "
                   "seat announces itself to")
      ->check(CLI::IsMember({"simple", "hub_peers"}))
      ->capture_default_str();
  serve->add_option("--discovery-servers", discovery_servers,
                    "the hub's listed nodes, address:port,... as the seats have them (hub_peers)");
  serve->add_option("--discovery-server-id", discovery_entry,
                    "the panel's entry in that list (hub_peers)");
  serve->add_option("--web-dir", o.web_dir, "the page's files")->capture_default_str();
  serve->add_option("--poll-ms", o.poll_ms, "how often the hub is asked for its status")
      ->check(CLI::Range(100, 60000))
      ->capture_default_str();
  serve->add_option("--max-event-clients", o.max_event_clients, "live clients at most")
      ->capture_default_str();
  serve
      ->add_option("--client-queue-events", o.client_queue_events,
                   "events a live client may fall behind before it is dropped")
      ->check(CLI::Range(1, 4096))
      ->capture_default_str();

  std::string accounts_file;
  std::string user;
  std::string role;
  int iterations = cabin_panel::kDefaultIterations;
  CLI::App* add = app.add_subcommand("add-user", "add or replace an account (password on stdin)");
  add->add_option("--accounts", accounts_file, "the accounts file")->required();
  add->add_option("--user", user, "1..32 of [a-z0-9._-]")->required();
  add->add_option("--role", role, "viewer, crew or maintenance")->required();
  add->add_option("--iterations", iterations, "PBKDF2 iterations")->capture_default_str();

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  if (*add) return add_user(accounts_file, user, role, iterations);

  if (o.control_socket.empty()) o.control_socket = cabin_hub::default_control_socket(domain);
  if (dds_insecure && !o.dds_security_dir.empty()) {
    std::cerr << "cabin-panel: --dds-security and --dds-insecure exclude each other\n";
    return kExitUsage;
  }
  o.dds_enabled = dds_insecure || !o.dds_security_dir.empty();
  if (discovery == "hub_peers") {
    std::string why;
    const std::optional<proto::Discovery> listed =
        proto::listed_node_discovery(discovery_servers, discovery_entry, &why);
    if (!listed) {
      std::cerr << "cabin-panel: --discovery hub_peers: " << why << "\n";
      return kExitUsage;
    }
    o.dds_discovery = *listed;
  }
  o.dds_domain = domain;
  o.dds_cabin_network = dds_profile == "cabin";
  cabin_panel::PanelLog log;
  std::unique_ptr<cabin_panel::PanelServer> server;
  try {
    server = std::make_unique<cabin_panel::PanelServer>(o, log);
  } catch (const std::exception& e) {
    log.event("error", "start_failed", {{"why", e.what()}});
    std::cerr << "cabin-panel: " << e.what() << "\n";
    return kExitUsage;
  }
  try {
    server->run();
  } catch (const std::exception& e) {
    log.event("error", "failed", {{"why", e.what()}});
    return kExitFailed;
  }
  return 0;
}
