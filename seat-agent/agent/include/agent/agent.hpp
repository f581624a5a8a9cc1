// The seat agent's app layer: the one loop read -> update -> write, written once. Pure: the
// caller passes board frames and a monotonic clock in milliseconds and sends the bytes it gets
// back; no Asio, no files, no threads. The process (seat_agent_main.cpp, agent_runtime.hpp) wires
// it to the serial link, timers, the control socket and the status file; unit tests drive it
// with hand-made frames and a fake clock.
//
//   seat_agent::SeatAgent agent(config, [](const seat_agent::AgentEvent& e) { log(e); });
//   agent.on_link_state(LinkState::kConnected, "frames arriving", now_ms);
//   link.send(agent.on_frame(frame, now_ms));     // every frame: pipeline -> metrics ->
//                                                 // controller -> supervisor -> command
//   link.send(agent.on_tick(now_ms));             // every period: catches stale data
//   agent.set_lockout(false, LockoutReason::kNone, seq, "hub");  // from a link: origin named
//   seat_agent::AgentStatus s = agent.status();
//
// What goes to the board is always the supervisor's decision, never the controller's request:
//   v1      a Command with the next sequence number, the decision's valves and volts and the
//           configured watchdog period, after every frame (and from on_tick when frames are late,
//           while the link is up).
//   thesis  the two bytes for the decision, after every line: compressor running -> "11"
//           (inflate), any vent open -> "01" (deflate), else "00" (close). The thesis link
//           carries no volts (MC2 runs its own inflate level) and no per-spring valves: a
//           decision that fills or vents one air-spring moves both. on_tick sends nothing: the
//           sketch reads two bytes per line it prints, so extra bytes queue (architecture.md).
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "agent/agent_config.hpp"
#include "control/lumbar_controller.hpp"
#include "firmware_bridge/board_frame.hpp"
#include "firmware_bridge/decoder_stats.hpp"
#include "maintenance/maintenance.hpp"
#include "safety/safety_supervisor.hpp"
#include "sensing/metrics.hpp"
#include "sensing/pressure_map.hpp"
#include "sensing/pressure_pipeline.hpp"

namespace seat_agent {

// The link's state as the agent sees it (firmware_bridge::LinkState without the Asio header).
enum class AgentLinkState : std::uint8_t { kDisconnected, kConnected, kStale };
std::string_view to_string(AgentLinkState state);

// A structured log record: an event name and its fields, in order. The process prints them as
// one JSON object per line (or text); tests collect them.
enum class EventLevel : std::uint8_t { kDebug, kInfo, kWarn, kError };
using FieldValue = std::variant<std::string, std::int64_t, double, bool>;
struct AgentEvent {
  std::int64_t t_ms = 0;
  EventLevel level = EventLevel::kInfo;
  std::string name;  // "safety", "link", "lockout", "mode", "command", ...
  std::vector<std::pair<std::string, FieldValue>> fields;
  const FieldValue* field(std::string_view key) const;  // nullptr if absent
};
using EventSink = std::function<void(const AgentEvent&)>;

// The link's own counters, handed in by the adapter (the agent cannot see the port).
struct LinkStats {
  firmware_bridge::DecoderStats decoder;
  std::uint64_t opens = 0;
  std::uint64_t open_failures = 0;
  std::uint64_t read_errors = 0;
  std::uint64_t writes = 0;
  std::uint64_t writes_dropped = 0;
};

// A maintenance procedure as the status shows it.
struct MaintenanceStatus {
  bool running = false;
  MaintenanceKind kind = MaintenanceKind::kZeroCheck;
  std::string origin;            // who started it: "local", "hub"
  std::int64_t started_ms = 0;   // agent clock
  double planned_ms = 0;         // settle + measure over all phases (rig waits not included)
  RigRequest request;            // what must press on the mat now
  bool waiting_for_rig = false;  // the rig has not confirmed the request yet (frames not used)
  // The last record (finished or aborted).
  std::uint64_t records = 0;
  std::optional<MaintenanceKind> last_kind;
  bool last_passed = false;
  std::string last_summary;
};

// Where the pipeline's calibration set came from (docs/seat-agent.md "Calibration at start-up").
enum class CalibrationSource : std::uint8_t {
  kFactory,      // the mat's factory default (no calibration file, or the file is absent)
  kFile,         // the configured calibration file
  kMaintenance,  // a normalization / recalibration that passed on this seat since start
  kHub,          // the cabin hub's latest stored set for this seat (a replaced seat computer)
};
std::string_view to_string(CalibrationSource source);  // "factory", "file", "maintenance", "hub"

struct CalibrationStatus {
  CalibrationSource source = CalibrationSource::kFactory;
  std::string id;                            // CalibrationSet::id
  std::string set_id;                        // the cabin's id of a set from the hub
  std::optional<std::uint32_t> hub_version;  // the hub's version of it for this seat
  std::optional<std::int64_t> created_ms;    // when it was made (ms since epoch), if known
};

// A calibration set as the hub keeps it, for SeatAgent::restore_calibration.
struct StoredCalibration {
  std::string set_id;
  std::uint32_t version = 0;    // the hub's version for this seat
  std::int64_t created_ms = 0;  // [ms since epoch] when the seat that measured it made it
  std::string json_text;        // a calibration-set document (docs/sensing.md)
};

// Everything a technician, the status file, the control socket or the hub wants to know.
struct AgentStatus {
  std::string seat_id;
  firmware_bridge::Protocol protocol = firmware_bridge::Protocol::kV1;
  std::int64_t t_ms = 0;  // agent clock of the last step
  bool stopping = false;
  // Link and counters.
  AgentLinkState link = AgentLinkState::kDisconnected;
  std::string link_reason;
  std::uint64_t frames = 0;    // frames through the pipeline
  std::uint64_t steps = 0;     // supervisor updates (frames + ticks without frames)
  std::uint64_t commands = 0;  // commands handed out to send
  std::optional<std::int64_t> last_frame_age_ms;
  LinkStats link_stats;
  // Safety.
  safety::SafetyState safety_state = safety::SafetyState::kLockout;
  std::uint32_t faults = 0;
  bool adjustments_allowed = false;
  safety::KnownLockout lockout;
  std::optional<std::uint32_t> acked_lockout_seq;
  bool lockout_compliant = false;
  safety::ActuatorCommand command;             // the last decision sent
  std::optional<std::uint16_t> command_seq;    // v1: its sequence number
  safety::ActuatorCommand controller_request;  // what the controller asked for
  // Pneumatics of the newest frame.
  bool pneumatics_valid = false;
  double cabin_kpa = 0;
  std::array<double, 2> gauge_kpa{};
  std::optional<double> inlet_gauge_kpa;              // v1 only
  std::optional<double> supply_volts;                 // v1 only
  std::optional<firmware_bridge::BoardStatus> board;  // v1: what the board says it applies
  // Control.
  ControlMode mode = ControlMode::kOff;
  int manual_level = 0;
  ControllerStatus controller;
  // Metrics of the newest frame.
  bool has_contact = false;
  double brd_percent = 0;
  double peak_kpa = 0;
  int peak_sensor_id = 0;
  double contact_area_m2 = 0;
  double total_force_n = 0;
  RegionArray region_share{};
  int excluded_count = 0;
  int saturated_count = 0;
  MaintenanceStatus maintenance;
  CalibrationStatus calibration;  // the set the pipeline uses
};

// A finished (or aborted) maintenance procedure, for the runtime to log, save and report.
struct MaintenanceOutcome {
  MaintenanceRecord record;
  std::string origin;
  // Normalization / recalibration that passed: the new set, already applied to the pipeline.
  std::optional<CalibrationSet> calibration;
};

// What a command returned: ok, or why not; note says what else the caller should know.
struct CommandResult {
  bool ok = true;
  std::string error;
  std::string note;
  static CommandResult failure(std::string why) { return {false, std::move(why), {}}; }
};

class SeatAgent {
 public:
  // Throws std::invalid_argument / CalibrationError if the configuration does not hold together
  // (the loader validates first, so this only happens to hand-made configurations).
  explicit SeatAgent(const AgentConfig& config, EventSink events = {});

  // A good frame at t_ms: one full step. Returns the bytes for the board (empty: send nothing).
  std::vector<std::uint8_t> on_frame(const firmware_bridge::BoardFrame& frame, std::int64_t t_ms);
  // Call at least once per frame period. Steps without a frame when none came for 1.5 periods,
  // so stale data is caught; v1: returns the (safe) command while the link is up.
  std::vector<std::uint8_t> on_tick(std::int64_t t_ms);
  // A step now, without waiting for the next frame: after a lockout change or an emergency stop,
  // so the board gets the compressor-off command within the command's transit rather than a
  // frame period later, and the status says so at once. v1: the command to send now; thesis:
  // empty (the sketch reads two bytes per line it prints, so the "00" follows the next line).
  std::vector<std::uint8_t> step_now(std::int64_t t_ms);
  void on_link_state(AgentLinkState state, std::string_view why, std::int64_t t_ms);
  void update_link_stats(const LinkStats& stats) { status_.link_stats = stats; }

  // Commands from the links, each naming its origin: "local" (the control socket) or "hub" (the
  // cabin hub over DDS). They take effect in the next step; the supervisor still has the last word.
  CommandResult set_lockout(bool active, safety::LockoutReason reason,
                            std::optional<std::uint32_t> seq = std::nullopt,
                            std::string_view origin = "local");
  CommandResult set_lockout_unknown(std::string_view why, std::string_view origin = "local");
  CommandResult set_mode(ControlMode mode, std::optional<int> manual_level = std::nullopt,
                         std::string_view origin = "local");
  CommandResult set_manual_level(int level, std::string_view origin = "local");
  CommandResult set_preference(const PassengerPreference& preference,
                               std::string_view origin = "local");
  CommandResult emergency_stop(std::string_view origin = "local");
  // The hub's CabinState.depressurized (origin "hub"): the supervisor latches a depressurization
  // on it, whatever this seat's own readings, and refuses a reset while it is set.
  void set_hub_depressurized(bool depressurized) { inputs_.hub_depressurized = depressurized; }
  CommandResult reset(std::string_view origin = "local");

  // Maintenance (docs/seat-agent.md "Maintenance"). Starts a procedure now, or says why not:
  // the lockout must be known and off, no latched fault, the supervisor normal, frames arriving,
  // the seat empty, a rig configured (maintenance.rig_device) for all but the zero check, and
  // nothing else running. While it runs the controller is idle and the air-springs are vented
  // (the supervisor still has the last word); frames feed the procedure once the rig has
  // confirmed the current request (rig_applied). A lockout, a safety state other than normal, a
  // fault, a link loss, contact on the mat while nothing should press on it, or abort_maintenance
  // end it with a failed record saying why.
  CommandResult start_maintenance(MaintenanceKind kind, std::int64_t t_ms,
                                  std::string_view origin = "local");
  CommandResult abort_maintenance(std::string_view why, std::int64_t t_ms);
  // The load the rig must apply and has not confirmed yet (nullopt: nothing to send).
  std::optional<RigRequest> pending_rig_request() const;
  // The rig answered OK to request (ignored unless it is the current one).
  void rig_applied(const RigRequest& request, std::int64_t t_ms);
  bool maintenance_running() const { return procedure_ != nullptr; }
  // The record of the procedure that ended, once (nullopt: none since the last call).
  std::optional<MaintenanceOutcome> take_maintenance_outcome();

  // Clean stop: from now on every command is the safe one (valves closed, compressor off).
  // Returns the first such command to send now (v1; thesis: empty, "00" goes after the next
  // line). stop_confirmed() once the board shows it applied it (v1: its status echo; thesis:
  // a line printed after the one the "00" followed).
  std::vector<std::uint8_t> begin_stop(std::int64_t t_ms);
  bool stop_confirmed() const { return stop_confirmed_; }

  AgentStatus status() const;
  const safety::SafetyDecision& decision() const { return supervisor_.last(); }
  const PressureMap& pressure_map() const { return pipeline_.map(); }
  // The calibration the pipeline uses (a passed normalization / recalibration replaces it).
  const CalibrationSet& calibration() const { return pipeline_.calibration(); }
  // The hub's latest set for this seat (a replaced seat computer gets its mat's calibration
  // back). Applied only while the seat runs on its mat's factory default: a set of its own (the
  // calibration file, or a procedure passed since start) is the seat's own measurement and is
  // never replaced by the hub's copy, which is at best the same set and at worst an older one.
  // Refused, and nothing changes, when a procedure is running or the set does not parse or fit
  // this mat (sensor count, curves, finite gains > 0: CalibrationSet::validate); the result says
  // why. On success the pipeline uses it from the next frame and the status says "hub".
  CommandResult restore_calibration(const StoredCalibration& stored, std::int64_t t_ms);
  // True while restore_calibration would take a set (the seat has none of its own).
  bool wants_hub_calibration() const {
    return calibration_status_.source == CalibrationSource::kFactory;
  }
  const Metrics& metrics() const { return metrics_; }
  const AgentConfig& config() const { return config_; }
  // The bytes encoding a decision for this protocol (exposed for tests and docs).
  std::vector<std::uint8_t> encode(const safety::ActuatorCommand& command);

 private:
  void step(std::int64_t t_ms, const firmware_bridge::BoardFrame* frame);
  std::vector<std::uint8_t> command_bytes();
  void emit(std::int64_t t_ms, EventLevel level, std::string name,
            std::vector<std::pair<std::string, FieldValue>> fields) const;
  void log_decision(const safety::SafetyDecision& decision);
  void check_maintenance(std::int64_t t_ms, const firmware_bridge::BoardFrame* frame,
                         const safety::SafetyDecision& decision);
  void end_maintenance(std::int64_t t_ms, const std::optional<std::string>& aborted);
  void judge_mat(std::int64_t t_ms);

  AgentConfig config_;
  EventSink events_;
  PressurePipeline pipeline_;
  LumbarController controller_;
  safety::SafetySupervisor supervisor_;
  Metrics metrics_;
  safety::SafetyInputs inputs_;
  PneumaticReading pneumatics_;
  AgentStatus status_;  // the parts kept up to date per step; status() adds the rest
  std::int64_t period_ms_ = 40;
  std::int64_t last_step_ms_ = 0;
  bool stepped_ = false;
  std::optional<std::int64_t> last_frame_ms_;
  std::uint16_t next_seq_ = 1;
  std::optional<std::uint16_t> last_sent_seq_;
  // Thesis link: what the board does with the last two bytes sent (both air-springs together).
  std::optional<safety::ActuatorCommand> thesis_applied_;
  bool emergency_pulse_ = false;
  bool reset_pulse_ = false;
  bool was_allowed_ = false;
  std::uint32_t local_lockout_seq_ = 0;
  // Maintenance.
  std::unique_ptr<MaintenanceProcedure> procedure_;
  const NormalizationProcedure* normalization_ = nullptr;  // procedure_, when it is one
  const RecalibrationProcedure* recalibration_ = nullptr;
  std::optional<RigRequest> rig_confirmed_;  // the request the rig has confirmed
  std::int64_t rig_confirmed_ms_ = 0;
  std::optional<MaintenanceOutcome> outcome_;
  CalibrationStatus calibration_status_;
  // FAULT_CALIBRATION: a configured file absent (until a set of the seat's own arrives), or a
  // normalization / recalibration that failed (until one passes).
  bool calibration_missing_ = false;
  bool calibration_failed_ = false;
  // FAULT_MAT_SENSOR: shorted or saturated cells, held kMatFaultHoldMs either way.
  bool mat_fault_ = false;
  std::optional<std::int64_t> mat_fault_change_since_ms_;
  // Clean stop.
  bool stopping_ = false;
  bool stop_confirmed_ = false;
  std::optional<std::uint16_t> first_safe_seq_;
  int thesis_lines_since_stop_ = 0;
};

}  // namespace seat_agent
