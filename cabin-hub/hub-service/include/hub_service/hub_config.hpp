// The cabin hub's configuration: the thresholds and timings of cabin_hub_core, the lockout
// phases, and the process's DDS and control-socket settings, read from a JSON file
// (config/cabin-hub.example.json). Every key is optional (defaults below); each is declared once,
// in the parameter table in hub_config.cpp (its range, unit and meaning), which reads the file,
// prints the defaults and the reference in docs/cabin-hub.md. An unknown key, a value of the wrong
// type or out of range is an error naming the key path
// ("depressurization.level_limit_ft: expected a number in [1000, 40000], got \"high\"").
//
//   cabin_hub::HubConfig config = cabin_hub::load_hub_config("/etc/cabin/hub.json");  // throws
//   cabin_hub::HubConfig same = cabin_hub::parse_hub_config(text, "hub.json");         // throws
//   std::cout << cabin_hub::default_hub_config_json();  // every key with its default
#pragma once

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "common/local_control.hpp"
#include "hub_core/cabin_pressure.hpp"
#include "hub_core/compliance.hpp"
#include "hub_core/flight_phase.hpp"
#include "hub_core/profile_book.hpp"
#include "hub_core/types.hpp"
#include "proto/discovery.hpp"

namespace cabin_hub {

struct HubConfig {
  AggregatorConfig pressure{};
  DepressurizationConfig depressurization{};
  // On a latched depressurization the hub also orders an emergency lockout (reason emergency).
  bool depressurization_lockout = true;
  FlightPhaseConfig phases{};
  ComplianceConfig compliance{};  // silent_after_ms: the seat silence timeout
  ProfileLimits profiles{};
  TimeMs state_period_ms = 1000;       // CabinState refresh (and pressure aggregation) period
  TimeMs command_valid_ms = 10'000;    // SeatCommand.valid_until_ms - issued_ms
  TimeMs seat_seen_write_ms = 60'000;  // how often a seat's last_seen_ms is written to the DB
  int db_busy_timeout_ms = 200;        // a busy write waits this long, then is retried later
  TimeMs retry_min_ms = 100;           // back-off of retried writes: doubles up to retry_max_ms
  TimeMs retry_max_ms = 5000;
  // Writes queued at most; beyond it a seat's record or calibration set is not taken (the seat
  // keeps it and sends it again), so a database that stays down costs no unbounded memory.
  std::size_t max_queued_writes = 10'000;
  TimeMs storage_alarm_after_ms = 10'000;  // a database busy this long raises the storage alarm
  // Process settings (cabin_hub_main); command-line options override them.
  std::string dds_profile = "loopback";  // "loopback" or "cabin"
  std::string dds_profiles_file{};       // Fast DDS XML profiles; empty: the built-in default
  // The hub's node directory from cabin-pki; empty: the hub starts only with --insecure.
  std::string dds_security_dir{};
  // How the hub's participant discovers (docs/cabin-network.md "Discovery"): "simple";
  // "hub_peers" (simple discovery, listening for the seats' unicast announcements at entry
  // dds_discovery_server_id of the hub's nodes dds_discovery_servers, "address:port,..."); or
  // "server" (a Fast DDS discovery server at that entry of the cabin's servers).
  std::string dds_discovery = "simple";
  std::string dds_discovery_servers{};
  int dds_discovery_server_id = 0;
  // The cabin's layout: a seat-map file (one seat id per line, the format cabin-pki reads).
  std::string seat_map_file{};
  // Its seats, read by the process from seat_map_file (not a key of the file). Not empty: a seat
  // outside it is never registered, whatever it sends (a logged finding, counted).
  std::vector<std::string> seats{};
  std::string control_socket{};  // empty: /run/cabin-hub/cabin-hub-<domain>.sock
  // Who may use the control socket for what (group names; root and the hub's user: everything).
  common::PermissionGroups control_groups{};
  // The process writes the database after publishing (Hub::write_queued), not inside each call.
  // Set by cabin_hub_main, not read from the file; off, each call writes before it returns.
  bool write_behind = false;
};

class HubConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// source names the text in messages ("hub.json: ..."). Throws HubConfigError.
HubConfig parse_hub_config(std::string_view json_text, std::string_view source = "config");
HubConfig load_hub_config(const std::string& path);
// The hub participant's discovery from the dds.discovery* keys (after the command line's
// overrides). Throws HubConfigError naming the key.
proto::Discovery hub_discovery(const HubConfig& config);
// The built-in defaults as a JSON document with every key (`cabin-hub --print-config`).
std::string default_hub_config_json();
// Every key with its default, range, unit and meaning as a Markdown table (docs/cabin-hub.md
// "Configuration reference", `cabin-hub --print-config-reference`).
std::string hub_config_reference_markdown();

}  // namespace cabin_hub
