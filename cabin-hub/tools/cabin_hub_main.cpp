// cabin-hub: the cabin server's hub process (docs/cabin-hub.md).
//
//   cabin-hub --db /var/lib/cabin/hub.db --domain 3 --config /etc/cabin/hub.json
//   cabin-hub --db /tmp/hub.db --security /etc/cabin/pki/cabin-hub
//   cabin-hub --db /tmp/hub.db --insecure --dds-profile loopback --control-socket /tmp/hub.sock
//   cabin-hub --print-config | --print-config-reference   # the defaults; every key as Markdown
//   cabin-hub --check-config --config /etc/smart-seat/cabin-hub.json   # validate and exit
//
// Reads the command line and the configuration, then runs cabin_hub::HubRuntime: the Hub wired
// to the cabin network, the database and the control socket cabin-ctl talks to.
//
// Exit codes: 0 stopped by SIGINT/SIGTERM; 1 DDS or another runtime failure; 2 bad arguments or
// configuration; 3 the database cannot be used (locked, corrupt, newer schema, in use by another
// hub); 4 the control socket is in use or cannot be made; 5 neither --security nor --insecure,
// or the security files are unusable (missing, expired, foreign, another node's).
#include <CLI/CLI.hpp>
#include <cstdlib>
#include <exception>
#include <iostream>
#include <optional>
#include <string>
#include <utility>

#include "common/numbers.hpp"
#include "common/version.hpp"
#include "hub_runtime/hub_log.hpp"
#include "hub_runtime/hub_runtime.hpp"
#include "hub_service/hub_config.hpp"
#include "pki/error.hpp"
#include "pki/names.hpp"
#include "proto/dds.hpp"

namespace {

using Level = cabin_hub::LogEvent::Level;

constexpr int kExitRuntime = 1;
constexpr int kExitUsage = 2;
constexpr int kExitDatabase = 3;
constexpr int kExitSocket = 4;
constexpr int kExitSecurity = 5;  // no --security and no --insecure, or unusable security files

// $CABIN_DOMAIN: 0 when unset or empty, -1 when not an integer in 0..232.
int env_domain() {
  const char* text = std::getenv("CABIN_DOMAIN");
  if (text == nullptr || *text == '\0') return 0;
  const std::optional<int> v = common::parse_number<int>(text);
  return v && *v >= 0 && *v <= 232 ? *v : -1;
}

struct Arguments {
  std::string db_path;
  int domain = env_domain();
  std::string config_path;
  std::string dds_profile;
  std::string profiles_file;
  std::string socket_path;
  std::string security_dir;
  std::string seat_map;
  bool insecure = false;
  std::string discovery;
  std::string discovery_servers;
  int discovery_server_id = -1;
  std::string log_level = "info";
  bool check_config = false;
};

void add_options(CLI::App& app, Arguments& a) {
  // Required unless --check-config: checked after parsing.
  app.add_option("--db", a.db_path, "SQLite database (created and migrated if missing)");
  app.add_option("--domain", a.domain, "DDS domain id (default: $CABIN_DOMAIN, else 0)")
      ->check(CLI::Range(0, 232));
  app.add_option("--config", a.config_path, "hub configuration (JSON)")->check(CLI::ExistingFile);
  app.add_option("--dds-profile", a.dds_profile, "participant profile (default: the config's)")
      ->check(CLI::IsMember({"loopback", "cabin"}));
  app.add_option("--profiles", a.profiles_file,
                 "Fast DDS XML profiles (default: the config's, "
                 "else the source tree's)");
  app.add_option(
      "--control-socket", a.socket_path,
      "control socket (default: the config's, else /run/cabin-hub/cabin-hub-<domain>.sock)");
  app.add_option("--security", a.security_dir,
                 "the hub's node directory made by cabin-pki (default: the config's)");
  app.add_option("--seat-map", a.seat_map,
                 "the cabin's seats, one id per line (default: the config's seat_map)")
      ->check(CLI::ExistingFile);
  app.add_flag("--insecure", a.insecure,
               "join the cabin network without DDS Security (tests and comparisons only)");
  app.add_option("--discovery", a.discovery,
                 "simple, hub_peers or server: how the cabin's nodes find each other "
                 "(default: the config's dds.discovery)")
      ->check(CLI::IsMember({"simple", "hub_peers", "server"}));
  app.add_option("--discovery-servers", a.discovery_servers,
                 "the hub's nodes (hub_peers) or the discovery servers (server), "
                 "address:port,... (default: the config's)");
  app.add_option("--discovery-server-id", a.discovery_server_id,
                 "the hub's entry in that list (default: the config's)")
      ->check(CLI::Range(0, proto::kMaxDiscoveryServers - 1));
  app.add_option("--log-level", a.log_level, "debug, info, warn or error")
      ->check(CLI::IsMember({"debug", "info", "warn", "error"}));
  app.add_flag("--check-config", a.check_config,
               "validate the configuration (with the other options) and exit; needs no --db");
  // Callbacks run before --db is required: print and exit 0 as --help does.
  app.add_flag_callback(
      "--print-config",
      [] {
        std::cout << cabin_hub::default_hub_config_json();
        throw CLI::Success();
      },
      "print the built-in defaults as a configuration file and exit");
  app.add_flag_callback(
      "--print-config-reference",
      [] {
        std::cout << cabin_hub::hub_config_reference_markdown();
        throw CLI::Success();
      },
      "print every configuration key as a Markdown table and exit");
}

// The configuration file's settings (or the defaults), with the command line's over them.
// Throws HubConfigError (a seat map that cannot be read or parsed, too).
cabin_hub::HubConfig load_config(const Arguments& a) {
  cabin_hub::HubConfig config;
  if (!a.config_path.empty()) config = cabin_hub::load_hub_config(a.config_path);
  if (!a.dds_profile.empty()) config.dds_profile = a.dds_profile;
  if (!a.profiles_file.empty()) config.dds_profiles_file = a.profiles_file;
  if (!a.socket_path.empty()) config.control_socket = a.socket_path;
  if (!a.security_dir.empty()) config.dds_security_dir = a.security_dir;
  if (a.insecure) config.dds_security_dir.clear();
  if (!a.discovery.empty()) config.dds_discovery = a.discovery;
  if (!a.discovery_servers.empty()) config.dds_discovery_servers = a.discovery_servers;
  if (a.discovery_server_id >= 0) config.dds_discovery_server_id = a.discovery_server_id;
  (void)cabin_hub::hub_discovery(config);  // throws HubConfigError naming the key
  if (!a.seat_map.empty()) config.seat_map_file = a.seat_map;
  if (!config.seat_map_file.empty()) {
    try {
      config.seats = pki::read_seat_map(config.seat_map_file);
    } catch (const pki::PkiError& e) {
      throw cabin_hub::HubConfigError(std::string("seat_map: ") + e.what());
    }
  }
  return config;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"cabin-hub: the cabin server's hub (seats, phases, lockouts, profiles, records)"};
  common::add_version_flag(app, "cabin-hub");
  Arguments args;
  add_options(app, args);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : kExitUsage;
  }
  if (args.db_path.empty() && !args.check_config) {
    const int rc = app.exit(CLI::RequiredError("--db"));
    return rc == 0 ? 0 : kExitUsage;
  }

  const cabin_hub::HubLog log(args.log_level);
  if (args.domain < 0) {
    log.event(Level::kError, "bad_arguments",
              {{"error", "CABIN_DOMAIN must be an integer in 0..232"}});
    return kExitUsage;
  }
  cabin_hub::HubConfig config;
  try {
    config = load_config(args);
  } catch (const cabin_hub::HubConfigError& e) {
    log.event(Level::kError, "bad_config", {{"error", e.what()}});
    return kExitUsage;
  }

  if (config.dds_security_dir.empty() && !args.insecure) {
    log.event(Level::kError, "security_missing",
              {{"error",
                "the cabin network needs --security DIR (the hub's node directory from "
                "cabin-pki) or dds.security_dir; --insecure only for tests and comparisons"}});
    return kExitSecurity;
  }
  if (args.check_config) {
    std::cout << "cabin-hub: " << (args.config_path.empty() ? "command line" : args.config_path)
              << ": configuration valid\n";
    return 0;
  }

  cabin_hub::HubRuntime runtime(
      std::move(config),
      {.db_path = args.db_path, .domain = args.domain, .fallback_dds_profiles = CABIN_DDS_PROFILES},
      log);
  int rc = 0;
  try {
    rc = runtime.run() ? 0 : kExitRuntime;
  } catch (const cabin_hub::HubRuntimeError& e) {
    // Logged by the runtime. The hub never ran, so there is no "stopped" line.
    return e.failure() == cabin_hub::HubFailure::kDatabase ? kExitDatabase : kExitSocket;
  } catch (const proto::SecurityError& e) {
    log.event(Level::kError, "security_refused", {{"error", e.what()}});
    return kExitSecurity;
  } catch (const std::exception& e) {
    log.event(Level::kError, "failed", {{"error", e.what()}});
    rc = kExitRuntime;
  }
  log.event(Level::kInfo, "stopped", {{"exit_code", rc}});
  return rc;
}
