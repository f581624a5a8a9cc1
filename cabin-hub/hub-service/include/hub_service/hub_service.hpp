// The cabin hub's application layer: cabin_hub_core (pressure, phases, compliance, profiles)
// wired to the cabin's messages (proto's IDL types) and its database (storage::CabinStore), fed
// by values and the hub's clock (UTC ms). No DDS and no sockets here: cabin_hub::HubRuntime
// (cabin_hub_runtime) moves samples and control requests in and publishes what comes out, so
// every rule is testable with plain calls (hub-service/tests/hub_service_test.cpp).
//
//   storage::CabinStore store = ...;
//   cabin_hub::Hub hub(config, store, now_ms);
//   publish(hub.start(now_ms, restore));              // the first CabinState (restored phase)
//   publish(hub.on_seat_status(status, now_ms));      // validated; registers the seat
//   publish(hub.on_maintenance_record(rec, now_ms));  // stored once, then acknowledged
//   publish(hub.on_calibration_set(set, now_ms));     // the same for a seat's calibration set
//   publish(hub.on_calibration_request(req, now_ms)); // answered with the seat's latest set
//   cabin_hub::Reply r = hub.request_lockout(true, "turbulence", "crew", now_ms);
//   if (!r.ok()) print(r.message); else publish(r.output);
//   publish(hub.tick(now_ms));                        // call often (>= 10 Hz); 1 Hz work inside
//
// Incoming messages are checked with proto::validate() and storage's seat-id rule (row 1..999,
// letter A..K); a bad one is dropped, counted (counters()) and logged, never used. A seat exists
// for commands once it has sent a valid status, record or calibration set (now or on an earlier
// flight: the seats table); a command for any other seat is refused with
// RequestError::kUnknownSeat.
//
// Database writes go through an ordered in-memory queue: a busy database (kBusy, another
// writer) leaves the write queued and retried with back-off, so nothing is lost, and a seat's
// maintenance record is acknowledged only after it is stored (kInserted or kDuplicate).
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "cabinPubSubTypes.h"
#include "hub_core/cabin_pressure.hpp"
#include "hub_core/compliance.hpp"
#include "hub_core/flight_phase.hpp"
#include "hub_core/profile_book.hpp"
#include "hub_service/flight_state.hpp"
#include "hub_service/hub_config.hpp"
#include "hub_service/reply.hpp"
#include "storage/cabin_store.hpp"

namespace cabin_hub {

struct HubCounters {
  std::uint64_t statuses = 0;
  std::uint64_t records = 0;
  std::uint64_t results = 0;
  std::uint64_t rejected = 0;             // invalid messages dropped
  std::uint64_t unknown_results = 0;      // CommandResults for commands the hub did not send
  std::uint64_t records_stored = 0;       // kInserted
  std::uint64_t records_duplicate = 0;    // kDuplicate (acknowledged again)
  std::uint64_t records_refused = 0;      // conflict or invalid: acknowledged with stored = false
  std::uint64_t calibrations = 0;         // CalibrationSetMsgs received (resends included)
  std::uint64_t calibrations_stored = 0;  // new versions
  std::uint64_t calibrations_duplicate = 0;  // resends of a stored set (acknowledged again)
  std::uint64_t calibrations_refused = 0;    // conflict or invalid: acked with stored = false
  std::uint64_t calibration_requests = 0;    // CalibrationRequests answered
  std::uint64_t seat_units = 0;              // SeatUnits received
  std::uint64_t units_installed = 0;         // installations stored (a new unit at a seat)
  std::uint64_t calibrations_restored = 0;   // ... with a stored set (found = true)
  std::uint64_t write_retries = 0;           // busy writes retried
  std::uint64_t write_failures = 0;          // writes dropped on a non-busy error (logged)
  std::uint64_t unknown_seat = 0;            // messages from seats outside the seat map
  std::uint64_t records_deferred = 0;        // records and sets not taken: the write queue was full
  std::uint64_t writes_dropped = 0;          // audit entries and seat rows beyond twice the bound
  std::string last_rejection{};
};

// The hub's own trouble (CabinState.hub_alarms, status, log): raised with its cause, cleared
// when the cause is gone. None of them holds back a lockout or tells a seat to drop a record.
struct HubAlarm {
  std::uint32_t bit = 0;  // cabin::HUB_ALARM_*
  std::string cause{};    // "io: database or disk is full"
  TimeMs since_ms = 0;
};
std::string_view alarm_name(std::uint32_t bit);  // "storage", "write_queue", "state_file"

struct LogEvent {
  enum class Level : std::uint8_t { kDebug, kInfo, kWarn, kError };
  Level level = Level::kInfo;
  std::string event{};  // "seat_registered", "record_stored", ...
  nlohmann::json fields = nlohmann::json::object();
};
using LogSink = std::function<void(const LogEvent&)>;

class Hub {
 public:
  // The store must outlive the hub. now_ms: the hub's boot time (UTC ms), part of command ids.
  Hub(HubConfig config, storage::CabinStore& store, TimeMs now_ms, LogSink log = {});

  // Restores the flight phase, the crew lockout and the lockout seq (a restarted hub goes on
  // where it was, with a new seq every seat must acknowledge) and the known seats from the seats
  // table. The phase and crew lockout come from restore.saved when there is one (the audit trail
  // may lag it), else from the audit trail; the seq is above both. A damaged saved state adds a
  // crew lockout (reason crew) unless the trail has one. Returns the first CabinState.
  HubOutput start(TimeMs now_ms, const FlightRestore& restore = {});

  HubOutput on_seat_status(const cabin::SeatStatus& status, TimeMs now_ms);
  HubOutput on_maintenance_record(const cabin::MaintenanceRecord& record, TimeMs now_ms);
  HubOutput on_command_result(const cabin::CommandResult& result, TimeMs now_ms);
  // A seat's calibration set: stored once (a new version of that seat's sets), then acknowledged
  // with its version; a resend is acknowledged again. Registers the seat like a record.
  HubOutput on_calibration_set(const cabin::CalibrationSetMsg& set, TimeMs now_ms);
  // A seat asks for its latest stored calibration set: one CalibrationRestore at once (found,
  // or not with the reason). A set still queued for writing is not in the answer yet.
  HubOutput on_calibration_request(const cabin::CalibrationRequest& request, TimeMs now_ms);
  // A seat says which seat unit it is: a new unit at that seat is an installation (stored,
  // audited), ending the seat's previous unit's and the unit's previous seat's; the unit's own
  // calibration sets are what its seat gets back on request from then on. A request from that
  // seat answered "none" before its unit was known is answered again when the unit has a set.
  HubOutput on_seat_unit(const cabin::SeatUnit& unit, TimeMs now_ms);
  // Periodic work: CabinState every state_period_ms, pressure aggregation and depressurization,
  // drift findings, silence, retried writes.
  HubOutput tick(TimeMs now_ms);

  // Crew and technician requests (cabin-ctl). actor: "crew", "crew:FA2", "tech:..." (audit).
  Reply request_phase(std::string_view phase, std::string_view actor, TimeMs now_ms);
  Reply request_lockout(bool on, std::string_view reason, std::string_view actor, TimeMs now_ms);
  Reply assign_passenger(std::string_view seat_id, std::string_view passenger_id,
                         std::optional<std::string> ideal_model,
                         std::optional<double> lumbar_preference, std::string_view actor,
                         TimeMs now_ms);
  Reply clear_passenger(std::string_view seat_id, std::string_view actor, TimeMs now_ms);
  // The ground asked for the passenger's erasure (gate-sync, docs/fleet.md): their profile is
  // deleted (queued, like every write), audited, forgotten by any seat entry assigned them, and
  // not learned again at this run's deboarding. Answers whether the hub held a profile.
  Reply erase_passenger(std::string_view passenger_id, std::string_view actor, TimeMs now_ms);
  // The crew's manifest of the next flight's passengers (cabin-ctl manifest): checked, audited
  // ("manifest", the ids in its detail), which is where gate-sync reads it from.
  Reply take_manifest(const std::vector<std::string>& passengers, std::string_view actor,
                      TimeMs now_ms);
  // Their profiles as the ground merged them (gate-sync): each taken by warm_from_ground into
  // the passenger's profile (stored through the queue), so the next assignment starts warm; a
  // passenger erased in this run is not taken. Audited ("profiles_loaded").
  Reply load_profiles(const nlohmann::json& profiles, std::string_view actor, TimeMs now_ms);
  // A seat unit's calibration set measured on another aircraft (gate-sync, docs/fleet.md), for
  // the unit installed at one of this hub's seats: checked, then stored through the queue under
  // "<aircraft>/<set_id>" at the unit's seat, so the seat's next calibration request is answered
  // with it. Answers "queued", "duplicate" (held), "not_newer" (the hub restores a set of the
  // unit made as late or later) or "conflict" (another document under that id: kept, audited as
  // a finding); never replaces a stored set.
  Reply import_calibration(const nlohmann::json& set, std::string_view actor, TimeMs now_ms);
  Reply start_maintenance(std::string_view seat_id, std::string_view kind, std::string_view actor,
                          TimeMs now_ms);
  Reply reset_faults(std::string_view seat_id, std::string_view actor, TimeMs now_ms);
  Reply reset_depressurization(std::string_view actor, TimeMs now_ms);

  // The control protocol (docs/cabin-hub.md): {"cmd": "status" | "phase" | "lockout" | ...}.
  // caller: who asked, from the socket ({"uid", "gid", "pid"}); it goes into every audit entry
  // the request makes, beside the actor label the client sent.
  Reply handle_request(const nlohmann::json& request, TimeMs now_ms,
                       const nlohmann::json& caller = nullptr);

  // The cabin for cabin-ctl status: phase, lockout, pressure, one entry per seat in cabin order.
  nlohmann::json status(TimeMs now_ms) const;

  // Tries the queued writes now, ignoring the back-off (at shutdown). True when none is left.
  bool flush_now(TimeMs now_ms, HubOutput& out);
  // With HubConfig::write_behind: the database writes the calls since the last one queued (audit,
  // records, profiles), and the MaintenanceAcks of the records stored. The process calls it
  // after publishing what those calls produced, so a lockout goes out before its audit row is
  // written and a seat's acknowledgement is not stamped late by the writes of the seats before it.
  HubOutput write_queued(TimeMs now_ms);
  std::size_t pending_writes() const { return writes_.size(); }
  // The process's own failures (the flight-state file) join the hub's alarms; a raised alarm's
  // cause is updated, its since_ms kept. The next CabinState carries them.
  void raise_alarm(std::uint32_t bit, std::string cause, TimeMs now_ms);
  void clear_alarm(std::uint32_t bit, TimeMs now_ms);
  std::uint32_t alarm_bits() const;
  const std::map<std::uint32_t, HubAlarm>& alarms() const { return alarms_; }
  const HubCounters& counters() const { return counters_; }
  FlightPhase phase() const { return fsm_.phase(); }
  // What the seats are told now; the process saves it before publishing a change of it.
  FlightState flight_state() const;
  const LockoutState& lockout() const { return fsm_.lockout(); }
  const DepressurizationState& depressurization() const { return depressurization_.state(); }
  const CabinPressureEstimate& pressure() const { return estimate_; }

 private:
  struct CommandInfo {
    std::string command_id;
    cabin::CommandKind kind = cabin::CMD_RESET_FAULT;
    TimeMs issued_ms = 0;
    std::optional<bool> ok;  // unset until the seat answers
    std::string message;
  };
  struct SeatEntry {
    std::optional<cabin::SeatStatus> last;
    TimeMs last_ms = 0;
    TimeMs stored_seen_ms = 0;  // last seats-table write
    bool silent_logged = false;
    std::uint32_t audited_ack_seq = 0;
    std::string assigned_passenger;
    std::optional<CommandInfo> last_command;
  };
  struct RecordWrite {
    storage::StoredRecord record;
    bool from_seat = true;  // acknowledge once stored
  };
  struct SeatWrite {
    std::string seat_id;
    TimeMs seen_ms = 0;
  };
  struct CalibrationWrite {
    storage::StoredCalibrationSet set;
    std::string record_id;  // the procedure's record, for the audit entry
    // A set brought from another aircraft: who handed it over and where it was measured (no
    // seat to acknowledge). Empty for a seat's own.
    std::string imported_by{};
    nlohmann::json origin{};
  };
  struct InstallWrite {
    std::string seat_id;
    std::string unit_serial;
    TimeMs at_ms = 0;
  };
  struct ErasureWrite {
    std::string passenger_id;
  };
  using Write = std::variant<SeatWrite, RecordWrite, storage::Profile, storage::AuditEntry,
                             CalibrationWrite, InstallWrite, ErasureWrite>;
  // What keeps a write queued: the storage fault it met; none when it is done (stored, or
  // refused for its own fault).
  using Kept = std::optional<storage::Error>;
  struct SeatOrder {
    using is_transparent = void;
    bool operator()(std::string_view a, std::string_view b) const;
  };

  // The member functions are defined across hub-service/src/, one file per job; the private ones
  // below are grouped by that file.

  // hub_service.cpp
  void log(LogEvent::Level level, std::string event, nlohmann::json fields = {}) const;
  bool reject(std::string why, TimeMs now_ms);

  // hub_seats.cpp: the seat registry
  SeatEntry& register_seat(const std::string& seat_id, TimeMs now_ms);
  bool known_seat(std::string_view seat_id) const;
  bool outside_seat_map(const std::string& seat_id, std::string_view type);
  std::optional<Reply> check_seat(std::string_view seat_id) const;
  void check_silence(TimeMs now_ms);

  // hub_phases.cpp: phases and lockouts
  void lockout_changed(std::string_view actor, TimeMs now_ms);
  void note_lockout_ack(SeatEntry& seat, const std::string& seat_id,
                        const cabin::SeatStatus& status, TimeMs now_ms);
  void check_lockout_complied(TimeMs now_ms);
  void clear_all_passengers(std::string_view actor, TimeMs now_ms, Reply& reply);

  // hub_pressure.cpp: the cabin's pressure, depressurization, drifting sensors
  void aggregate(TimeMs now_ms);
  void detect_depressurization(TimeMs now_ms);
  void queue_drift_findings();

  // hub_commands.cpp: commands to seats
  cabin::SeatCommand new_command(const std::string& seat_id, cabin::CommandKind kind,
                                 TimeMs now_ms);
  void send(cabin::SeatCommand command, std::string_view actor, TimeMs now_ms, Reply& reply);

  // hub_profiles.cpp: passenger profiles
  storage::Result<std::optional<storage::Profile>> find_profile(const std::string& passenger_id);
  void resend_profile_if_restarted(const SeatEntry& seat, const std::string& seat_id,
                                   const cabin::SeatStatus& status, TimeMs now_ms, HubOutput& out);
  void deboard(std::string_view actor, TimeMs now_ms);
  void deboard_seat(const std::string& seat_id, SeatEntry& seat, std::string_view actor,
                    TimeMs now_ms);

  // hub_records.cpp: maintenance records and calibration sets, stored then acknowledged
  Kept apply_record(const RecordWrite& write, TimeMs now_ms, HubOutput& out);
  Kept apply_calibration(const CalibrationWrite& write, TimeMs now_ms, HubOutput& out);
  Kept imported_calibration(const CalibrationWrite& write,
                            const storage::Result<storage::CalibrationSaved>& saved, TimeMs now_ms);

  // hub_units.cpp: seat units and their installations
  void load_installations();
  Kept apply_install(const InstallWrite& write, TimeMs now_ms);
  // The stored set to restore to a seat: its unit's latest when the seat's unit is known, else
  // the seat's latest; kNotFound when there is none.
  storage::Result<storage::StoredCalibrationSet> set_to_restore(const std::string& seat_id);

  // hub_control.cpp: a control request, checked, to the requests above
  Reply dispatch_request(const nlohmann::json& request, TimeMs now_ms);

  // hub_write_queue.cpp: the ordered queue of database writes
  void audit(TimeMs now_ms, std::string_view actor, std::string_view kind,
             std::optional<std::string> seat_id, nlohmann::json detail);
  void flush(TimeMs now_ms, HubOutput& out, bool ignore_backoff);
  void write_pending(TimeMs now_ms, HubOutput& out, bool ignore_backoff);
  // A seat's record or calibration set (id) may join the queue: false when it is queued already
  // (a resend) or the queue is full (deferred: the seat sends it again).
  bool take_seat_write(const std::string& id, std::string_view what, TimeMs now_ms);
  // The hub's own writes (audit, seat rows) join the queue up to twice its bound.
  bool take_own_write(std::string_view what, const nlohmann::json& content);
  void write_kept(const storage::Error& error, TimeMs now_ms);
  Kept apply(const Write& write, TimeMs now_ms, HubOutput& out);
  Kept apply_seat(const SeatWrite& write);
  Kept apply_profile(const storage::Profile& profile);
  Kept apply_erasure(const ErasureWrite& write);
  Kept apply_audit(const storage::AuditEntry& entry);
  void write_failed(const std::string& what, const storage::Error& error);

  // hub_cabin_state.cpp: the CabinState broadcast
  cabin::CabinState build_state(TimeMs now_ms) const;
  cabin::CabinState make_state(TimeMs now_ms);
  void maybe_publish(TimeMs now_ms, HubOutput& out);

  // hub_status.cpp: the status document
  nlohmann::json seat_json(const std::string& seat_id, const SeatCompliance* compliance,
                           bool drifting, TimeMs now_ms) const;

  HubConfig config_;
  storage::CabinStore& store_;
  LogSink log_;
  TimeMs boot_ms_;
  FlightPhaseMachine fsm_;
  ComplianceTracker compliance_;
  CabinPressureAggregator aggregator_;
  DepressurizationDetector depressurization_;
  CabinPressureEstimate estimate_{};
  std::map<std::string, SeatEntry, SeatOrder> seats_;
  std::set<std::string, std::less<>> seats_in_db_;
  std::map<std::string, std::string, std::less<>> units_;  // seat -> its unit (stored or queued)
  // Requests answered "none" while their seat's unit was not known: answered again once it is.
  std::map<std::string, cabin::CalibrationRequest, std::less<>> answered_without_unit_;
  std::set<std::string, std::less<>> seat_map_;       // empty: no seat map configured
  std::set<std::string, std::less<>> unknown_seats_;  // logged once each (bounded)
  std::map<std::string, std::pair<std::string, cabin::CommandKind>, std::less<>> open_commands_;
  std::map<std::string, storage::Profile, std::less<>> profiles_;  // cache of stored + queued
  std::set<std::string, std::less<>> erased_;  // erased in this run: not learned again
  std::deque<Write> writes_;
  std::set<std::string, std::less<>> queued_seat_writes_;  // ids of the records and sets queued
  nlohmann::json caller_;  // the control request being handled: its peer, for audit()
  TimeMs retry_at_ms_ = 0;
  TimeMs backoff_ms_ = 0;
  std::optional<TimeMs> failing_since_ms_;  // the front write has been kept since
  std::map<std::uint32_t, HubAlarm> alarms_;
  std::uint64_t command_counter_ = 0;
  std::uint64_t state_seq_ = 0;
  std::optional<TimeMs> last_state_ms_;
  std::optional<TimeMs> last_aggregate_ms_;
  std::string published_signature_;
  std::string published_urgent_signature_;  // phase, lockout, depressurization
  bool lockout_complete_logged_ = false;
  HubCounters counters_;
};

}  // namespace cabin_hub
