// The seat-agent's configuration: one JSON file (docs/seat-agent.md "Configuration"), every key
// optional with its default in the structs here, so no file is needed. Each key is declared once,
// in the parameter table in agent_config.cpp (its range, unit and meaning), which reads the file,
// prints the defaults and the reference in the docs. Validated on load: an unknown key, a value of
// the wrong type or out of range is an error that names the file, the key and what is wrong
// ("seat.json: safety.overvoltage_v: 30 is above the 24 V maximum").
//
//   seat_agent::AgentConfig config = seat_agent::load_agent_config("seat.json");  // ConfigError
//   config.seat_id = "12C";                    // command-line overrides, then
//   config.validate("command line");           // cross-field checks, loads nothing
//   seat_agent::AgentConfig defaults;          // thesis mat, v1, 25 Hz, lockout unknown
#pragma once

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "common/local_control.hpp"
#include "control/lumbar_controller.hpp"
#include "firmware_bridge/board_frame.hpp"
#include "maintenance/maintenance_options.hpp"
#include "mat/mat_spec.hpp"
#include "safety/safety_supervisor.hpp"
#include "sensing/calibration_set.hpp"
#include "sensing/sensing_config.hpp"

namespace seat_agent {

class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr double kMinRateHz = 4.0;
inline constexpr double kMaxRateHz = 112.0;

// Who decides the lockout: "local" (the control socket) or "hub" (the cabin hub over DDS: its
// CabinState is the lockout and its silence means locked). Requests from any other origin are
// refused.
enum class LockoutSource : std::uint8_t { kLocal, kHub };
std::string_view to_string(LockoutSource source);
// The lockout before anybody has set it: unknown is treated as locked by the supervisor.
enum class InitialLockout : std::uint8_t { kUnknown, kLocked, kUnlocked };
std::string_view to_string(InitialLockout initial);

enum class LogFormat : std::uint8_t { kJson, kText };
enum class LogLevel : std::uint8_t { kDebug, kInfo, kWarn, kError };
std::string_view to_string(LogLevel level);
std::optional<LogLevel> parse_log_level(std::string_view text);  // debug|info|warn|error

struct LockoutConfig {
  LockoutSource source = LockoutSource::kLocal;
  InitialLockout initially = InitialLockout::kUnknown;
  safety::LockoutReason reason = safety::LockoutReason::kCrew;  // of an initial "locked"
};

struct PathsConfig {
  // "{seat}" is replaced by the seat id. Empty status_file: no status file.
  std::string status_file = "/tmp/seat-agent-{seat}.status.json";
  // The default's directory (/run/seat-agent) is made 0750 if missing and refused if looser.
  std::string control_socket = "/run/seat-agent/{seat}.sock";
  std::int64_t status_period_ms = 500;
};

// The cabin network (DDS, docs/cabin-network.md): used when lockout.source is "hub".
enum class DdsProfile : std::uint8_t { kLoopback, kCabin };  // cabin_loopback | cabin_network
std::string_view to_string(DdsProfile profile);
// How the seat finds the hub (docs/cabin-network.md "Discovery"): simple discovery, a client of
// the cabin's discovery servers (it then learns of the hub and the servers only; not with DDS
// Security on Fast DDS 2.9), or simple discovery by unicast toward the hub's nodes only
// (hub_peers: it then learns of, and authenticates, those only; works with DDS Security).
enum class CabinDiscovery : std::uint8_t { kSimple, kClient, kHubPeers };
std::string_view to_string(CabinDiscovery discovery);
struct CabinConfig {
  int domain_id = 0;  // 0..232; --domain overrides
  DdsProfile dds_profile = DdsProfile::kLoopback;
  std::string profiles_file;           // empty: $FASTRTPS_DEFAULT_PROFILES_FILE or
                                       // the code defaults (equal to the XML)
  std::int64_t hub_silence_ms = 3000;  // no CabinState for this long: locked
  // Persistent state (survives a reboot): not /tmp. "{seat}" is the seat id.
  std::string outbox = "/var/lib/seat-agent/{seat}.outbox.json";
  // The seat's node directory from cabin-pki ("{seat}" is the seat id); DDS Security with it.
  std::string security_dir;
  CabinDiscovery discovery = CabinDiscovery::kSimple;
  // "address:port,...": the discovery servers in server-id order (kClient) or the hub's nodes,
  // the hub first (kHubPeers); needed with either.
  std::string discovery_servers;
  bool insecure = false;  // --insecure only, never from a file: join without DDS Security
};

// Maintenance procedures (docs/seat-agent.md "Maintenance"): the technician's rig on its own
// serial line, where a new calibration goes, and each procedure's timings. The defaults are what a
// technician runs (docs/sensing.md "Maintenance procedures"); tests and the simulated cabin
// shorten them.
struct MaintenanceConfig {
  std::string rig_device;              // empty: no rig; only the zero check runs
  std::uint32_t rig_baud = 9600;       // the rig's line (a pty ignores it)
  std::int64_t rig_timeout_ms = 5000;  // an answer includes the actuator's ramp (12.5 N: 0.6 s)
  std::string calibration_out = "/tmp/seat-agent-{seat}.calibration.json";  // "{seat}": seat id
  PreconditioningOptions preconditioning;
  NormalizationOptions normalization;
  RecalibrationOptions recalibration;
  ZeroCheckOptions zero_check;
};

// Where `record` may write, and how much (docs/seat-agent.md "Recording").
struct RecordingConfig {
  std::string directory = "/var/lib/seat-agent/{seat}/recordings";  // "{seat}": the seat id
  std::int64_t max_bytes = 256LL * 1024 * 1024;  // a recording stops at this size
};

struct LoggingConfig {
  LogLevel level = LogLevel::kInfo;
  LogFormat format = LogFormat::kJson;
};

struct AgentConfig {
  std::string origin = "built-in defaults";  // the file it came from, for messages
  std::string seat_id;                       // "12C": 1-3 digits and a letter A-K
  std::string unit_serial;                   // "SU-2231-0457"; empty: the unit is not named
  std::string device;                        // serial device or pty path
  firmware_bridge::Protocol protocol = firmware_bridge::Protocol::kV1;
  std::uint32_t baud = 0;             // 0: the protocol's default (thesis 2400, v1 115200)
  double rate_hz = 25.0;              // the board's frame rate: the loop's period
  std::uint16_t watchdog_ms = 250;    // v1: sent in every command; the board goes safe after
  std::int64_t stale_after_ms = 200;  // no good frame for this long: link stale, safety stale
  std::string mat_file;               // empty: the embedded thesis mat
  std::string calibration_file;       // empty or absent: the thesis default built from the mat
  SensingConfig sensing;              // only creep on/off is in the file
  ControllerConfig controller;
  ControlMode initial_mode = ControlMode::kAuto;
  int initial_manual_level = 0;
  safety::SafetyConfig safety;  // stale_after_ms is set from the top-level key
  LockoutConfig lockout;
  PathsConfig paths;
  CabinConfig cabin;
  MaintenanceConfig maintenance;
  common::PermissionGroups control_groups;  // who may use the control socket for what
  RecordingConfig recording;
  LoggingConfig logging;

  // Loaded by load_agent_config (or set by the caller); the pipeline's inputs.
  mat::MatSpec mat = mat::MatSpec::thesis();
  std::optional<CalibrationSet> calibration;
  // calibration_file is set but no such file exists: the factory default (a new seat computer),
  // until the hub's stored set for this seat arrives (docs/seat-agent.md).
  bool calibration_file_absent = false;

  std::uint32_t effective_baud() const;
  // The period frames can arrive at: the rate, or what the line carries if that is slower.
  double frame_period_ms() const;
  // "{seat}" replaced.
  std::string status_file_path() const;
  std::string control_socket_path() const;
  std::string outbox_path() const;
  std::string security_dir() const;  // cabin.security_dir with the seat id in
  std::string calibration_out_path() const;
  std::string recording_directory() const;
  // The control socket is the default one: its directory is the agent's to make and check.
  bool default_control_socket() const;
  // After command-line overrides: the seat id and device are there, every key is in its range
  // (the file's checks), and the cross-field checks: the file's, then stale time and watchdog
  // against the frame period (the thesis line's capacity), the paths, the hub lockout. Throws
  // ConfigError naming `where` and the key.
  void validate(const std::string& where) const;
};

// 1-3 digits and one letter A-K in upper case ("12C", "3A", "101K").
bool is_valid_seat_id(std::string_view id);

// Parses a configuration document; origin names it in messages. Loads the mat and calibration
// files it names. Throws ConfigError.
AgentConfig parse_agent_config(std::string_view json_text, const std::string& origin);
// What parse_agent_config does before it opens any file: the document's keys read and checked
// (types, ranges, the checks between keys). mat and calibration stay the defaults. Throws
// ConfigError.
AgentConfig parse_agent_config_keys(std::string_view json_text, const std::string& origin);
AgentConfig load_agent_config(const std::string& path);
// The built-in defaults as a JSON document with every key (docs, `seat-agent --print-config`).
std::string default_agent_config_json();
// Every key with its default, range, unit and meaning as a Markdown table (docs/seat-agent.md
// "Configuration reference", `seat-agent --print-config-reference`).
std::string agent_config_reference_markdown();

}  // namespace seat_agent
