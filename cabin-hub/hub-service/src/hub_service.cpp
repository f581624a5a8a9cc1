#include "hub_service/hub_service.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <utility>

#include "hub_core/isa.hpp"
#include "proto/samples.hpp"
#include "proto/validate.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;

// cabin_hub's enums share the IDL's ordinals (types.hpp); these keep the casts honest.
static_assert(static_cast<int>(FlightPhase::kDeboarding) == cabin::PHASE_DEBOARDING);
static_assert(static_cast<int>(LockoutReason::kCrew) == cabin::LOCKOUT_CREW);
static_assert(static_cast<int>(IdealModel::kMergl) == cabin::IDEAL_MERGL);

constexpr std::string_view kHubActor = "hub";
constexpr std::string_view kUnknownMat = "unknown";  // SeatStatus carries no mat name
constexpr std::size_t kQueueWarnSize = 1000;         // queued writes worth a warning
// The seat counts in CabinState (reporting, pending) are republished at most this often.
constexpr TimeMs kCountsPeriodMs = 250;
// A seat may take this long to report a passenger it was just sent before it is sent again.
constexpr TimeMs kProfileResendAfterMs = 5000;
// Audit details of these kinds are read back at start to restore the hub.
constexpr std::string_view kLastDetailSql =
    "SELECT detail FROM audit_log WHERE kind = ?1 ORDER BY audit_id DESC LIMIT 1";

constexpr std::array<std::pair<std::uint32_t, std::string_view>, 10> kFaultNames = {{
    {cabin::FAULT_DEPRESSURIZATION, "depressurization"},
    {cabin::FAULT_SUPPLY_OVERVOLTAGE, "supply_overvoltage"},
    {cabin::FAULT_EMERGENCY_STOP, "emergency_stop"},
    {cabin::FAULT_BOARD_LINK, "board_link"},
    {cabin::FAULT_BOARD_WATCHDOG, "board_watchdog"},
    {cabin::FAULT_AIR_SPRING_OVERPRESSURE, "air_spring_overpressure"},
    {cabin::FAULT_PNEUMATIC_SENSOR, "pneumatic_sensor"},
    {cabin::FAULT_MAT_SENSOR, "mat_sensor"},
    {cabin::FAULT_LEAK, "leak"},
    {cabin::FAULT_CALIBRATION, "calibration"},
}};

json fault_names(std::uint32_t bits) {
  json out = json::array();
  for (const auto& [bit, name] : kFaultNames) {
    if ((bits & bit) != 0) out.push_back(name);
  }
  return out;
}

std::string_view mode_name(cabin::SeatMode mode) {
  switch (mode) {
    case cabin::MODE_OFF:
      return "off";
    case cabin::MODE_AUTO:
      return "auto";
    case cabin::MODE_MANUAL:
      return "manual";
    case cabin::MODE_LOCKED:
      return "locked";
    case cabin::MODE_SAFE:
      return "safe";
    case cabin::MODE_MAINTENANCE:
      return "maintenance";
  }
  return "unknown";
}

std::string_view command_name(cabin::CommandKind kind) {
  switch (kind) {
    case cabin::CMD_ASSIGN_PASSENGER:
      return "assign_passenger";
    case cabin::CMD_CLEAR_PASSENGER:
      return "clear_passenger";
    case cabin::CMD_SET_MODE:
      return "set_mode";
    case cabin::CMD_START_MAINTENANCE:
      return "start_maintenance";
    case cabin::CMD_RESET_FAULT:
      return "reset_fault";
  }
  return "unknown";
}

storage::MaintenanceKind to_storage(cabin::MaintenanceKind kind) {
  switch (kind) {
    case cabin::MAINT_PRECONDITION:
      return storage::MaintenanceKind::kPrecondition;
    case cabin::MAINT_NORMALIZE:
      return storage::MaintenanceKind::kNormalize;
    case cabin::MAINT_RECALIBRATE:
      return storage::MaintenanceKind::kRecalibrate;
    case cabin::MAINT_ZERO_CHECK:
      return storage::MaintenanceKind::kZeroCheck;
    case cabin::MAINT_FAULT:
      return storage::MaintenanceKind::kFault;
    case cabin::MAINT_FINDING:
      return storage::MaintenanceKind::kFinding;
  }
  return storage::MaintenanceKind::kFinding;  // unreachable: validate() checked the value
}

std::optional<cabin::MaintenanceKind> parse_procedure(std::string_view text) {
  if (text == "precondition") return cabin::MAINT_PRECONDITION;
  if (text == "normalize") return cabin::MAINT_NORMALIZE;
  if (text == "recalibrate") return cabin::MAINT_RECALIBRATE;
  if (text == "zero" || text == "zero_check") return cabin::MAINT_ZERO_CHECK;
  return std::nullopt;
}

// storage keeps a profile's learned part as JSON: {"air_spring_kpa": [lower, upper],
// "flights": n}, or {} before the first counted flight.
PassengerProfile to_core(const storage::Profile& p) {
  PassengerProfile out;
  out.passenger_id = p.passenger_id;
  out.ideal_model = static_cast<IdealModel>(p.ideal_model);
  out.lumbar_preference = p.lumbar_preference;
  out.updated_ms = p.updated_ms;
  const json learned = json::parse(p.learned_settings_json, nullptr, false);
  if (learned.is_object() && learned.contains("air_spring_kpa")) {
    const json& kpa = learned["air_spring_kpa"];
    if (kpa.is_array() && kpa.size() == 2 && kpa[0].is_number() && kpa[1].is_number()) {
      out.has_learned = true;
      out.learned_air_spring_kpa = {kpa[0].get<double>(), kpa[1].get<double>()};
      out.flights_learned = learned.value("flights", 1U);
    }
  }
  return out;
}

storage::Profile to_store(const PassengerProfile& p) {
  storage::Profile out;
  out.passenger_id = p.passenger_id;
  out.ideal_model = static_cast<storage::IdealModel>(p.ideal_model);
  out.lumbar_preference = p.lumbar_preference;
  out.updated_ms = p.updated_ms;
  json learned = json::object();
  if (p.has_learned) {
    learned["air_spring_kpa"] = {p.learned_air_spring_kpa[0], p.learned_air_spring_kpa[1]};
    learned["flights"] = p.flights_learned;
  }
  out.learned_settings_json = learned.dump();
  return out;
}

cabin::PassengerProfile to_idl(const PassengerProfile& p) {
  cabin::PassengerProfile out;
  out.passenger_id(p.passenger_id);
  out.ideal_model(static_cast<cabin::IdealModel>(p.ideal_model));
  out.lumbar_preference(static_cast<float>(p.lumbar_preference));
  out.has_learned(p.has_learned);
  out.learned_air_spring_kpa({static_cast<float>(p.learned_air_spring_kpa[0]),
                              static_cast<float>(p.learned_air_spring_kpa[1])});
  out.flights_learned(p.flights_learned);
  out.updated_ms(p.updated_ms);
  return out;
}

json profile_json(const PassengerProfile& p) {
  return {{"passenger", p.passenger_id},
          {"ideal_model", p.ideal_model == IdealModel::kMergl ? "mergl" : "zenk"},
          {"lumbar_preference", p.lumbar_preference},
          {"has_learned", p.has_learned},
          {"learned_air_spring_kpa", p.learned_air_spring_kpa},
          {"flights_learned", p.flights_learned},
          {"updated_ms", p.updated_ms}};
}

bool retryable(storage::ErrorCode code) {
  return code == storage::ErrorCode::kBusy || code == storage::ErrorCode::kLocked ||
         code == storage::ErrorCode::kIo;
}

// Row number and letter of a valid seat id ("12C" -> 12, 'C'); ids that are not seat ids sort
// last, as text.
std::pair<long, std::string_view> seat_key(std::string_view id) {
  std::size_t digits = 0;
  while (digits < id.size() && id[digits] >= '0' && id[digits] <= '9') ++digits;
  if (digits == 0 || digits > 6) return {1'000'000, id};
  return {std::stol(std::string(id.substr(0, digits))), id.substr(digits)};
}

// What subscribers care about: a change in any of it is published at once.
// What every seat must hear at once: the phase, the lockout, a depressurization.
std::string urgent_signature_of(const cabin::CabinState& s) {
  return std::to_string(s.phase()) + "/" + std::to_string(s.lockout_seq()) + "/" +
         std::to_string(s.lockout_active()) + "/" + std::to_string(s.depressurized());
}

// Plus the counts for the displays, which change with every seat's acknowledgement.
std::string signature_of(const cabin::CabinState& s) {
  return urgent_signature_of(s) + "/" + std::to_string(s.cabin_pressure_valid()) + "/" +
         std::to_string(s.seats_reporting()) + "/" + std::to_string(s.seats_pending());
}

Reply failure(RequestError error, std::string message) {
  Reply r;
  r.error = error;
  r.message = std::move(message);
  return r;
}

}  // namespace

std::string_view to_string(RequestError error) {
  switch (error) {
    case RequestError::kNone:
      return "ok";
    case RequestError::kBadRequest:
      return "bad_request";
    case RequestError::kUnknownSeat:
      return "unknown_seat";
    case RequestError::kRefused:
      return "refused";
    case RequestError::kStorage:
      return "storage";
  }
  return "internal";
}

void HubOutput::append(HubOutput&& other) {
  for (auto& s : other.states) states.push_back(std::move(s));
  for (auto& c : other.commands) commands.push_back(std::move(c));
  for (auto& a : other.acks) acks.push_back(std::move(a));
  for (auto& a : other.calibration_acks) calibration_acks.push_back(std::move(a));
  for (auto& r : other.calibration_restores) calibration_restores.push_back(std::move(r));
}

bool Hub::SeatOrder::operator()(std::string_view a, std::string_view b) const {
  return seat_key(a) < seat_key(b);
}

Hub::Hub(HubConfig config, storage::CabinStore& store, TimeMs now_ms, LogSink log)
    : config_(std::move(config)),
      store_(store),
      log_(std::move(log)),
      boot_ms_(now_ms),
      fsm_(config_.phases, FlightPhase::kBoarding, now_ms),
      compliance_(config_.compliance),
      aggregator_(config_.pressure),
      depressurization_(config_.depressurization) {}

void Hub::log(Level level, std::string event, json fields) const {
  if (!log_) return;
  if (!fields.is_object()) fields = json::object();
  log_(LogEvent{level, std::move(event), std::move(fields)});
}

bool Hub::reject(std::string why, TimeMs /*now_ms*/) {
  ++counters_.rejected;
  log(Level::kWarn, "message_rejected", {{"why", why}, {"rejected", counters_.rejected}});
  counters_.last_rejection = std::move(why);
  return false;
}

// ---- start ---------------------------------------------------------------------------------

HubOutput Hub::start(TimeMs now_ms) {
  if (auto seats = store_.seats(); seats.ok()) {
    for (const storage::Seat& s : *seats) seats_in_db_.insert(s.seat_id);
  } else {
    log(Level::kError, "seats_unreadable", {{"error", seats.error().message}});
  }
  auto last_detail = [&](std::string_view kind) -> json {
    auto stmt = store_.database().cached(kLastDetailSql);
    if (!stmt.ok()) return json();
    (*stmt)->bind(1, kind);
    auto row = (*stmt)->step();
    if (!row.ok() || !*row) return json();
    return json::parse((*stmt)->column_text(0), nullptr, false);
  };
  FlightPhase phase = FlightPhase::kBoarding;
  LockoutReason crew = LockoutReason::kNone;
  std::uint32_t seq = 0;
  const json phase_detail = last_detail(storage::audit_kind::kPhase);
  if (phase_detail.is_object() && phase_detail.contains("to") && phase_detail["to"].is_string()) {
    phase = parse_flight_phase(phase_detail["to"].get<std::string>()).value_or(phase);
  }
  const json lockout_detail = last_detail(storage::audit_kind::kLockout);
  if (lockout_detail.is_object()) {
    if (lockout_detail.contains("seq") && lockout_detail["seq"].is_number_unsigned()) {
      seq = lockout_detail["seq"].get<std::uint32_t>();
    }
    if (lockout_detail.contains("crew") && lockout_detail["crew"].is_string()) {
      crew = parse_lockout_reason(lockout_detail["crew"].get<std::string>())
                 .value_or(LockoutReason::kNone);
    }
  }
  fsm_ = FlightPhaseMachine(config_.phases, phase, now_ms, seq);
  if (crew != LockoutReason::kNone) (void)fsm_.crew_lockout(crew, now_ms);
  log(Level::kInfo, "hub_started",
      {{"phase", to_string(phase)},
       {"crew_lockout", to_string(crew)},
       {"lockout_seq", fsm_.lockout().seq},
       {"known_seats", seats_in_db_.size()},
       {"db", store_.path()}});
  lockout_changed(kHubActor, now_ms);
  HubOutput out;
  flush(now_ms, out, true);
  out.states.push_back(make_state(now_ms));
  return out;
}

// ---- seats ---------------------------------------------------------------------------------

bool Hub::known_seat(std::string_view seat_id) const {
  return seats_.find(seat_id) != seats_.end() || seats_in_db_.count(seat_id) > 0;
}

Hub::SeatEntry& Hub::register_seat(const std::string& seat_id, TimeMs now_ms) {
  auto it = seats_.find(seat_id);
  if (it == seats_.end()) {
    it = seats_.emplace(seat_id, SeatEntry{}).first;
    log(Level::kInfo, "seat_registered",
        {{"seat", seat_id}, {"known_before", seats_in_db_.count(seat_id) > 0}});
    writes_.push_back(SeatWrite{seat_id, now_ms});
    it->second.stored_seen_ms = now_ms;
  } else if (now_ms - it->second.stored_seen_ms >= config_.seat_seen_write_ms) {
    writes_.push_back(SeatWrite{seat_id, now_ms});
    it->second.stored_seen_ms = now_ms;
  }
  return it->second;
}

std::optional<Reply> Hub::check_seat(std::string_view seat_id) const {
  if (storage::Status s = storage::validate_seat_id(seat_id); !s.ok()) {
    return failure(RequestError::kBadRequest, s.error().message);
  }
  if (!known_seat(seat_id)) {
    return failure(RequestError::kUnknownSeat,
                   "unknown seat " + std::string(seat_id) +
                       ": no status or record from it has ever reached the hub");
  }
  return std::nullopt;
}

HubOutput Hub::on_seat_status(const cabin::SeatStatus& status, TimeMs now_ms) {
  HubOutput out;
  ++counters_.statuses;
  if (std::string why = proto::validate(status); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  const std::string id = status.seat_id().to_string();
  if (storage::Status s = storage::validate_seat_id(id); !s.ok()) {
    reject("SeatStatus: " + s.error().message, now_ms);
    return out;
  }
  SeatEntry& seat = register_seat(id, now_ms);
  if (seat.silent_logged) log(Level::kInfo, "seat_heard_again", {{"seat", id}});
  seat.silent_logged = false;
  seat.last = status;
  seat.last_ms = now_ms;
  compliance_.on_status(
      {id, status.acked_lockout_seq(), status.compressor_off(), status.lockout_compliant()},
      now_ms);
  if (status.seat_cabin_pressure_valid()) {
    (void)aggregator_.add_reading(id, status.seat_cabin_pressure_kpa(), now_ms);
  }
  // A seat that reports no passenger while one is assigned has restarted (a new seat computer,
  // a crashed agent): it gets the profile again, so the passenger keeps their settings.
  if (!seat.assigned_passenger.empty() && status.passenger_id().to_string().empty() &&
      seat.last_command && now_ms - seat.last_command->issued_ms >= kProfileResendAfterMs) {
    const std::string passenger = seat.assigned_passenger;
    Reply resent = assign_passenger(id, passenger, std::nullopt, std::nullopt, kHubActor, now_ms);
    log(resent.ok() ? Level::kInfo : Level::kWarn, "profile_resent",
        {{"seat", id},
         {"passenger", passenger},
         {"cause", "the seat reports no passenger (restarted)"},
         {"ok", resent.ok()}});
    out.append(std::move(resent.output));
  }
  const LockoutState& lockout = fsm_.lockout();
  if (status.acked_lockout_seq() >= lockout.seq && seat.audited_ack_seq < lockout.seq &&
      (!lockout.active || status.compressor_off())) {
    seat.audited_ack_seq = lockout.seq;
    audit(now_ms, "seat:" + id, storage::audit_kind::kAck, id,
          {{"lockout_seq", lockout.seq},
           {"active", lockout.active},
           {"latency_ms", now_ms - lockout.since_ms},
           {"compliant", status.lockout_compliant()}});
  }
  if (lockout.active && !lockout_complete_logged_) {
    const ComplianceReport report = compliance_.report(now_ms);
    if (report.all_compliant()) {
      lockout_complete_logged_ = true;
      log(Level::kInfo, "lockout_complied",
          {{"lockout_seq", lockout.seq},
           {"seats", report.seats},
           {"after_ms", now_ms - lockout.since_ms}});
      audit(now_ms, kHubActor, storage::audit_kind::kLockout, std::nullopt,
            {{"seq", lockout.seq},
             {"active", true},
             {"reason", to_string(lockout.reason)},
             {"crew", to_string(fsm_.crew_demand())},
             {"all_compliant", report.seats},
             {"after_ms", now_ms - lockout.since_ms}});
    }
  }
  flush(now_ms, out, false);
  maybe_publish(now_ms, out);
  return out;
}

// ---- records and results -------------------------------------------------------------------

HubOutput Hub::on_maintenance_record(const cabin::MaintenanceRecord& record, TimeMs now_ms) {
  HubOutput out;
  ++counters_.records;
  if (std::string why = proto::validate(record); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  const std::string id = record.seat_id().to_string();
  if (storage::Status s = storage::validate_seat_id(id); !s.ok()) {
    reject("MaintenanceRecord: " + s.error().message, now_ms);
    return out;
  }
  register_seat(id, now_ms);  // a record may come before the seat's first status
  storage::MaintenanceRecord r;
  r.record_id = record.record_id().to_string();
  r.seat_id = id;
  r.kind = to_storage(record.kind());
  r.started_ms = record.started_ms();
  r.finished_ms = record.finished_ms();
  r.passed = record.passed();
  r.summary = record.summary().to_string();
  r.details_json = record.details_json().to_string();
  if (r.details_json.empty()) r.details_json = "{}";
  r.duration_ms = record.duration_ms();
  writes_.push_back(RecordWrite{std::move(r), true});
  flush(now_ms, out, false);
  return out;
}

HubOutput Hub::on_command_result(const cabin::CommandResult& result, TimeMs now_ms) {
  HubOutput out;
  ++counters_.results;
  if (std::string why = proto::validate(result); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  const std::string command_id = result.command_id().to_string();
  auto it = open_commands_.find(command_id);
  if (it == open_commands_.end()) {
    ++counters_.unknown_results;
    log(Level::kDebug, "command_result_unknown",
        {{"seat", result.seat_id().to_string()}, {"command_id", command_id}});
    return out;
  }
  const std::string seat_id = result.seat_id().to_string();
  if (it->second.first != seat_id) {
    reject("CommandResult " + command_id + ": from seat " + seat_id + ", but the command went to " +
               it->second.first,
           now_ms);
    return out;
  }
  SeatEntry& seat = seats_[seat_id];
  if (seat.last_command && seat.last_command->command_id == command_id) {
    seat.last_command->ok = result.ok();
    seat.last_command->message = result.message().to_string();
  }
  log(result.ok() ? Level::kInfo : Level::kWarn, "command_result",
      {{"seat", seat_id},
       {"command_id", command_id},
       {"kind", command_name(it->second.second)},
       {"ok", result.ok()},
       {"message", result.message().to_string()}});
  audit(now_ms, "seat:" + seat_id, storage::audit_kind::kCommand, seat_id,
        {{"command_id", command_id},
         {"kind", command_name(it->second.second)},
         {"ok", result.ok()},
         {"message", result.message().to_string()}});
  open_commands_.erase(it);
  flush(now_ms, out, false);
  return out;
}

// ---- calibration sets ----------------------------------------------------------------------

HubOutput Hub::on_calibration_set(const cabin::CalibrationSetMsg& set, TimeMs now_ms) {
  HubOutput out;
  ++counters_.calibrations;
  if (std::string why = proto::validate(set); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  const std::string id = set.seat_id().to_string();
  if (storage::Status s = storage::validate_seat_id(id); !s.ok()) {
    reject("CalibrationSetMsg: " + s.error().message, now_ms);
    return out;
  }
  register_seat(id, now_ms);  // queued before the set: the set's foreign key needs the seat
  CalibrationWrite w;
  w.set.set_id = set.set_id().to_string();
  w.set.seat_id = id;
  w.set.format_version = set.format_version();
  w.set.mat_name = set.mat_name().to_string();
  w.set.created_ms = set.created_ms();
  w.set.calibration_json = set.calibration_json().to_string();
  w.record_id = set.record_id().to_string();
  writes_.push_back(std::move(w));
  flush(now_ms, out, false);
  return out;
}

HubOutput Hub::on_calibration_request(const cabin::CalibrationRequest& request, TimeMs now_ms) {
  HubOutput out;
  if (std::string why = proto::validate(request); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  const std::string id = request.seat_id().to_string();
  if (storage::Status s = storage::validate_seat_id(id); !s.ok()) {
    reject("CalibrationRequest: " + s.error().message, now_ms);
    return out;
  }
  ++counters_.calibration_requests;
  cabin::CalibrationRestore r;
  r.seat_id(id);
  r.request_id(request.request_id());
  r.hub_time_ms(now_ms);
  r.found(false);
  storage::Result<storage::CalibrationSet> latest = store_.latest_calibration(id);
  if (!latest.ok() && latest.code() != storage::ErrorCode::kNotFound) {
    // Locked or unreadable now is not "nothing stored": leave the request unanswered, and the
    // seat asks again (backing off to 30 s) instead of settling on its factory default.
    log(Level::kWarn, "calibration_request_unanswered",
        {{"seat", id},
         {"request_id", request.request_id().to_string()},
         {"error", latest.error().message}});
    return out;
  }
  std::string why_not;
  if (!latest.ok()) {
    why_not = latest.code() == storage::ErrorCode::kNotFound
                  ? "no calibration set stored for seat " + id
                  : latest.error().message;
  } else if (latest->calibration_json.size() >= cabin::CALIBRATION_JSON_MAX) {
    why_not = "stored set version " + std::to_string(latest->version) + " has " +
              std::to_string(latest->calibration_json.size()) +
              " bytes, too large for CALIBRATION_JSON_MAX";
  } else {
    r.found(true);
    r.set_id(latest->set_id);
    r.version(static_cast<std::uint32_t>(latest->version));
    r.format_version(static_cast<std::uint16_t>(latest->format_version));
    r.mat_name(latest->mat_name);
    r.created_ms(latest->created_ms);
    r.received_ms(latest->received_ms);
    r.calibration_json(latest->calibration_json);
  }
  r.message(why_not.substr(0, cabin::MESSAGE_MAX));
  if (std::string bad = proto::validate(r); !bad.empty()) {
    // A stored set this build cannot vouch for (written by another tool): say so, send none.
    why_not = "stored set not sent: " + bad;
    r = cabin::CalibrationRestore{};
    r.seat_id(id);
    r.request_id(request.request_id());
    r.hub_time_ms(now_ms);
    r.found(false);
    r.message(why_not.substr(0, cabin::MESSAGE_MAX));
  }
  const bool none_stored = !latest.ok() && latest.code() == storage::ErrorCode::kNotFound;
  if (r.found()) ++counters_.calibrations_restored;
  log(r.found() || none_stored ? Level::kInfo : Level::kError,
      r.found() ? "calibration_restore" : "calibration_restore_none",
      {{"seat", id},
       {"request_id", request.request_id().to_string()},
       {"seat_mat", request.mat_name().to_string()},
       {"set_id", r.set_id().to_string()},
       {"version", r.version()},
       {"why_not", why_not}});
  out.calibration_restores.push_back(std::move(r));
  return out;
}

// ---- periodic ------------------------------------------------------------------------------

HubOutput Hub::tick(TimeMs now_ms) {
  HubOutput out;
  flush(now_ms, out, false);
  if (!last_aggregate_ms_ || now_ms - *last_aggregate_ms_ >= config_.state_period_ms) {
    last_aggregate_ms_ = now_ms;
    aggregate(now_ms);
    check_silence(now_ms);
    flush(now_ms, out, false);
  }
  if (!last_state_ms_ || now_ms - *last_state_ms_ >= config_.state_period_ms) {
    out.states.push_back(make_state(now_ms));
  } else {
    maybe_publish(now_ms, out);
  }
  return out;
}

void Hub::aggregate(TimeMs now_ms) {
  estimate_ = aggregator_.update(now_ms);
  if (estimate_.valid) {
    const bool was = depressurization_.state().latched;
    const DepressurizationState& d = depressurization_.update(estimate_.altitude_ft, now_ms);
    if (!was && d.latched) {
      log(Level::kError, "depressurization",
          {{"cause", to_string(d.cause)},
           {"altitude_ft", d.altitude_ft},
           {"climb_fpm", d.climb_rate_fpm},
           {"pressure_kpa", estimate_.pressure_kpa}});
      audit(now_ms, kHubActor, storage::audit_kind::kFinding, std::nullopt,
            {{"depressurization", to_string(d.cause)},
             {"altitude_ft", d.altitude_ft},
             {"climb_fpm", d.climb_rate_fpm},
             {"pressure_kpa", estimate_.pressure_kpa}});
      if (config_.depressurization_lockout && fsm_.crew_demand() != LockoutReason::kEmergency) {
        const std::uint32_t seq = fsm_.lockout().seq;
        (void)fsm_.crew_lockout(LockoutReason::kEmergency, now_ms);
        if (fsm_.lockout().seq != seq) lockout_changed(kHubActor, now_ms);
      }
    }
  }
  for (const DriftFinding& f : aggregator_.take_findings()) {
    storage::MaintenanceRecord r;
    r.record_id = "hub-drift-" + f.seat_id + "-" + std::to_string(f.since_ms);
    r.seat_id = f.seat_id;
    r.kind = storage::MaintenanceKind::kFinding;
    r.started_ms = f.since_ms;
    r.finished_ms = std::max(f.since_ms, f.reported_ms);
    r.passed = false;
    r.summary = "cabin-pressure sensor drifts: " + std::to_string(f.offset_kpa) +
                " kPa from the cabin median for " +
                std::to_string((r.finished_ms - r.started_ms) / 1000) + " s";
    r.details_json = json{
        {"offset_kpa", f.offset_kpa},
        {"threshold_kpa", config_.pressure.drift_threshold_kpa},
        {"since_ms",
         f.since_ms}}.dump();
    r.duration_ms = r.finished_ms - r.started_ms;
    log(Level::kWarn, "drift_finding",
        {{"seat", f.seat_id}, {"offset_kpa", f.offset_kpa}, {"record_id", r.record_id}});
    if (known_seat(f.seat_id)) writes_.push_back(RecordWrite{std::move(r), false});
  }
}

void Hub::check_silence(TimeMs now_ms) {
  for (auto& [id, seat] : seats_) {
    if (!seat.last || seat.silent_logged) continue;
    if (now_ms - seat.last_ms > config_.compliance.silent_after_ms) {
      seat.silent_logged = true;
      log(Level::kWarn, "seat_silent", {{"seat", id}, {"silent_ms", now_ms - seat.last_ms}});
    }
  }
}

cabin::CabinState Hub::build_state(TimeMs now_ms) const {
  cabin::CabinState s = proto::make_cabin_state(now_ms);
  const LockoutState& lockout = fsm_.lockout();
  s.phase(static_cast<cabin::FlightPhase>(fsm_.phase()));
  s.lockout_active(lockout.active);
  s.lockout_reason(static_cast<cabin::LockoutReason>(lockout.reason));
  s.lockout_seq(lockout.seq);
  // Outside what validate() accepts for altitude the estimate is no use to anyone.
  const bool pressure_ok = estimate_.valid && estimate_.altitude_ft >= proto::kCabinAltitudeMinFt &&
                           estimate_.altitude_ft <= proto::kCabinAltitudeMaxFt;
  s.cabin_pressure_valid(pressure_ok);
  if (pressure_ok) {
    s.cabin_pressure_kpa(static_cast<float>(estimate_.pressure_kpa));
    s.cabin_altitude_ft(static_cast<float>(estimate_.altitude_ft));
    s.cabin_climb_fpm(static_cast<float>(depressurization_.state().climb_rate_fpm));
  }
  s.depressurized(depressurization_.state().latched);
  const ComplianceReport report = compliance_.report(now_ms);
  std::size_t reporting = 0;
  for (const auto& [id, seat] : seats_) {
    if (seat.last && now_ms - seat.last_ms <= config_.compliance.silent_after_ms) ++reporting;
  }
  s.seats_reporting(static_cast<std::uint16_t>(std::min<std::size_t>(reporting, 65535)));
  s.seats_pending(static_cast<std::uint16_t>(std::min<std::size_t>(report.pending.size(), 65535)));
  return s;
}

cabin::CabinState Hub::make_state(TimeMs now_ms) {
  cabin::CabinState s = build_state(now_ms);
  s.sample_seq(++state_seq_);
  published_signature_ = signature_of(s);
  published_urgent_signature_ = urgent_signature_of(s);
  last_state_ms_ = now_ms;
  return s;
}

// A change of the phase, the lockout or the depressurization goes out at once. A change of the
// counts alone waits kCountsPeriodMs: republishing the CabinState to every seat on each
// acknowledgement would put 30 fan-outs on the hub's one thread just while the last seats'
// acknowledgements are arriving (the system benchmark measured it: lockout-off acks spread to
// 90 ms).
void Hub::maybe_publish(TimeMs now_ms, HubOutput& out) {
  if (!out.states.empty()) return;
  const cabin::CabinState next = build_state(now_ms);
  const std::string signature = signature_of(next);
  if (signature == published_signature_) return;
  const bool urgent = urgent_signature_of(next) != published_urgent_signature_;
  if (!urgent && last_state_ms_ && now_ms - *last_state_ms_ < kCountsPeriodMs) return;
  out.states.push_back(make_state(now_ms));
}

// ---- writes --------------------------------------------------------------------------------

void Hub::audit(TimeMs now_ms, std::string_view actor, std::string_view kind,
                std::optional<std::string> seat_id, json detail) {
  storage::AuditEntry e;
  e.time_ms = now_ms;
  e.actor = std::string(actor);
  e.kind = std::string(kind);
  e.seat_id = std::move(seat_id);
  e.detail = detail.dump();
  writes_.push_back(std::move(e));
}

bool Hub::flush_now(TimeMs now_ms, HubOutput& out) {
  flush(now_ms, out, true);
  return writes_.empty();
}

HubOutput Hub::write_queued(TimeMs now_ms) {
  HubOutput out;
  write_pending(now_ms, out, false);
  return out;
}

void Hub::flush(TimeMs now_ms, HubOutput& out, bool ignore_backoff) {
  if (config_.write_behind && !ignore_backoff) return;  // the process calls write_queued()
  write_pending(now_ms, out, ignore_backoff);
}

void Hub::write_pending(TimeMs now_ms, HubOutput& out, bool ignore_backoff) {
  if (!ignore_backoff && now_ms < retry_at_ms_) return;
  while (!writes_.empty()) {
    Write write = std::move(writes_.front());
    writes_.pop_front();
    if (!apply(write, now_ms, out)) {
      writes_.push_front(std::move(write));
      ++counters_.write_retries;
      backoff_ms_ =
          backoff_ms_ == 0 ? config_.retry_min_ms : std::min(2 * backoff_ms_, config_.retry_max_ms);
      retry_at_ms_ = now_ms + backoff_ms_;
      log(Level::kWarn, "db_busy", {{"queued", writes_.size()}, {"retry_in_ms", backoff_ms_}});
      if (writes_.size() > kQueueWarnSize) {
        log(Level::kError, "db_queue_long", {{"queued", writes_.size()}});
      }
      return;
    }
    backoff_ms_ = 0;
  }
}

bool Hub::apply(Write& write, TimeMs now_ms, HubOutput& out) {
  auto failed = [&](const std::string& what, const storage::Error& e) {
    ++counters_.write_failures;
    log(Level::kError, "db_write_failed",
        {{"what", what}, {"code", storage::to_string(e.code)}, {"error", e.message}});
  };
  if (auto* seat = std::get_if<SeatWrite>(&write)) {
    storage::Status s = store_.upsert_seat(seat->seat_id, kUnknownMat, seat->seen_ms);
    if (!s.ok() && retryable(s.code())) return false;
    if (!s.ok()) {
      failed("seat " + seat->seat_id, s.error());
    } else {
      seats_in_db_.insert(seat->seat_id);
    }
    return true;
  }
  if (auto* rec = std::get_if<RecordWrite>(&write)) {
    const storage::MaintenanceRecord& r = rec->record;
    storage::Result<storage::InsertOutcome> stored = store_.record_maintenance(r);
    if (!stored.ok() && retryable(stored.code())) return false;
    cabin::MaintenanceAck ack;
    ack.seat_id(r.seat_id);
    ack.record_id(r.record_id);
    ack.hub_time_ms(now_ms);
    if (stored.ok()) {
      const bool inserted = *stored == storage::InsertOutcome::kInserted;
      ++(inserted ? counters_.records_stored : counters_.records_duplicate);
      log(Level::kInfo, inserted ? "record_stored" : "record_duplicate",
          {{"seat", r.seat_id}, {"record_id", r.record_id}, {"kind", storage::to_string(r.kind)}});
      ack.stored(true);
      ack.message(inserted ? "stored" : "already stored");
    } else {
      ++counters_.records_refused;
      failed("record " + r.record_id, stored.error());
      ack.stored(false);
      std::string message = stored.error().message.substr(0, cabin::MESSAGE_MAX);
      ack.message(message);
      if (stored.code() == storage::ErrorCode::kConflict) {
        audit(now_ms, kHubActor, storage::audit_kind::kFinding, r.seat_id,
              {{"record_id", r.record_id}, {"conflict", stored.error().message}});
      }
    }
    if (rec->from_seat) out.acks.push_back(std::move(ack));
    return true;
  }
  if (auto* profile = std::get_if<storage::Profile>(&write)) {
    storage::Result<storage::ProfileWrite> put = store_.put_profile(*profile);
    if (!put.ok() && retryable(put.code())) return false;
    if (!put.ok()) {
      failed("profile " + profile->passenger_id, put.error());
    } else {
      log(Level::kInfo, "profile_written",
          {{"passenger", profile->passenger_id}, {"write", storage::to_string(*put)}});
    }
    return true;
  }
  if (auto* cal = std::get_if<CalibrationWrite>(&write))
    return apply_calibration(*cal, now_ms, out);
  auto& entry = std::get<storage::AuditEntry>(write);
  storage::Result<std::int64_t> appended = store_.append_audit(entry);
  if (!appended.ok() && retryable(appended.code())) return false;
  if (!appended.ok()) failed("audit " + entry.kind, appended.error());
  return true;
}

// Stored (a new version, or a resend of a stored one): acknowledged as stored with its version.
// The same id with other content, or a set the store refuses: acknowledged as not stored, so the
// seat drops it (resending cannot help); a conflict is audited as a finding.
bool Hub::apply_calibration(const CalibrationWrite& write, TimeMs now_ms, HubOutput& out) {
  const storage::CalibrationSet& set = write.set;
  storage::Result<storage::CalibrationSaved> saved = store_.save_calibration(set);
  if (!saved.ok() && retryable(saved.code())) return false;
  cabin::CalibrationAck ack;
  ack.seat_id(set.seat_id);
  ack.set_id(set.set_id);
  ack.hub_time_ms(now_ms);
  if (saved.ok()) {
    const bool inserted = saved->outcome == storage::InsertOutcome::kInserted;
    ++(inserted ? counters_.calibrations_stored : counters_.calibrations_duplicate);
    log(Level::kInfo, inserted ? "calibration_stored" : "calibration_duplicate",
        {{"seat", set.seat_id},
         {"set_id", set.set_id},
         {"version", saved->version},
         {"record_id", write.record_id}});
    if (inserted) {
      audit(now_ms, "seat:" + set.seat_id, storage::audit_kind::kCalibration, set.seat_id,
            {{"set_id", set.set_id},
             {"version", saved->version},
             {"record_id", write.record_id},
             {"mat", set.mat_name},
             {"created_ms", set.created_ms}});
    }
    ack.stored(true);
    ack.version(static_cast<std::uint32_t>(saved->version));
    ack.message(inserted ? "stored" : "already stored");
  } else {
    ++counters_.calibrations_refused;
    ++counters_.write_failures;
    log(Level::kError, "calibration_refused",
        {{"seat", set.seat_id},
         {"set_id", set.set_id},
         {"code", storage::to_string(saved.code())},
         {"error", saved.error().message}});
    ack.stored(false);
    ack.version(0);
    ack.message(saved.error().message.substr(0, cabin::MESSAGE_MAX));
    if (saved.code() == storage::ErrorCode::kConflict) {
      audit(now_ms, kHubActor, storage::audit_kind::kFinding, set.seat_id,
            {{"set_id", set.set_id}, {"conflict", saved.error().message}});
    }
  }
  out.calibration_acks.push_back(std::move(ack));
  return true;
}

// ---- crew requests -------------------------------------------------------------------------

void Hub::lockout_changed(std::string_view actor, TimeMs now_ms) {
  const LockoutState& l = fsm_.lockout();
  compliance_.on_lockout(l.seq, l.active, now_ms);
  lockout_complete_logged_ = false;
  log(Level::kInfo, "lockout",
      {{"active", l.active},
       {"reason", to_string(l.reason)},
       {"seq", l.seq},
       {"by", std::string(actor)}});
  audit(now_ms, actor, storage::audit_kind::kLockout, std::nullopt,
        {{"seq", l.seq},
         {"active", l.active},
         {"reason", to_string(l.reason)},
         {"crew", to_string(fsm_.crew_demand())}});
}

Reply Hub::request_phase(std::string_view phase, std::string_view actor, TimeMs now_ms) {
  std::string name(phase);
  std::replace(name.begin(), name.end(), '-', '_');
  if (name == "take_off") name = "takeoff";
  const std::optional<FlightPhase> to = parse_flight_phase(name);
  if (!to) {
    return failure(RequestError::kBadRequest,
                   "unknown phase '" + std::string(phase) +
                       "' (boarding, taxi_out, takeoff, climb, cruise, descent, approach, "
                       "landing, taxi_in, deboarding)");
  }
  const FlightPhase from = fsm_.phase();
  const std::uint32_t seq = fsm_.lockout().seq;
  if (Outcome o = fsm_.transition(*to, now_ms); !o) {
    std::string allowed;
    for (std::size_t i = 0; i < kFlightPhaseCount; ++i) {
      const auto next = static_cast<FlightPhase>(i);
      if (next != from && FlightPhaseMachine::transition_allowed(from, next)) {
        allowed += (allowed.empty() ? "" : ", ") + std::string(to_string(next));
      }
    }
    return failure(RequestError::kRefused,
                   o.error + (allowed.empty() ? ""
                                              : " (from " + std::string(to_string(from)) + ": " +
                                                    allowed + ")"));
  }
  Reply reply;
  if (fsm_.lockout().seq != seq) lockout_changed(actor, now_ms);
  audit(now_ms, actor, storage::audit_kind::kPhase, std::nullopt,
        {{"from", to_string(from)}, {"to", to_string(*to)}, {"lockout_seq", fsm_.lockout().seq}});
  log(Level::kInfo, "phase",
      {{"from", to_string(from)}, {"to", to_string(*to)}, {"by", std::string(actor)}});
  if (*to == FlightPhase::kDeboarding) deboard(actor, now_ms);
  reply.result = {{"from", to_string(from)},
                  {"phase", to_string(*to)},
                  {"lockout",
                   {{"active", fsm_.lockout().active},
                    {"reason", to_string(fsm_.lockout().reason)},
                    {"seq", fsm_.lockout().seq}}}};
  if (*to == FlightPhase::kDeboarding) {
    for (auto& [id, seat] : seats_) {
      if (!seat.last) continue;
      send(new_command(id, cabin::CMD_CLEAR_PASSENGER, now_ms), actor, now_ms, reply);
    }
    reply.result.erase("command_id");
  }
  flush(now_ms, reply.output, false);
  maybe_publish(now_ms, reply.output);
  return reply;
}

Reply Hub::request_lockout(bool on, std::string_view reason, std::string_view actor,
                           TimeMs now_ms) {
  const std::uint32_t seq = fsm_.lockout().seq;
  if (on) {
    const std::optional<LockoutReason> r = parse_lockout_reason(reason);
    if (!r || (*r != LockoutReason::kTurbulence && *r != LockoutReason::kEmergency &&
               *r != LockoutReason::kCrew)) {
      return failure(RequestError::kBadRequest,
                     "lockout reason '" + std::string(reason) +
                         "' is not one the crew can give (turbulence, emergency, crew)");
    }
    if (Outcome o = fsm_.crew_lockout(*r, now_ms); !o) {
      return failure(RequestError::kBadRequest, o.error);
    }
  } else if (Outcome o = fsm_.crew_release(now_ms); !o) {
    return failure(RequestError::kRefused, o.error);
  }
  Reply reply;
  const LockoutState& l = fsm_.lockout();
  if (l.seq != seq) lockout_changed(actor, now_ms);
  reply.result = {{"active", l.active},
                  {"reason", to_string(l.reason)},
                  {"seq", l.seq},
                  {"changed", l.seq != seq},
                  {"phase", to_string(fsm_.phase())}};
  if (!on && l.active) {
    reply.result["note"] = "the " + std::string(to_string(fsm_.phase())) +
                           " phase keeps its own lockout (" + std::string(to_string(l.reason)) +
                           ")";
  }
  flush(now_ms, reply.output, false);
  maybe_publish(now_ms, reply.output);
  return reply;
}

cabin::SeatCommand Hub::new_command(const std::string& seat_id, cabin::CommandKind kind,
                                    TimeMs now_ms) {
  cabin::SeatCommand c;
  c.seat_id(seat_id);
  c.command_id("hub-" + std::to_string(boot_ms_) + "-" + std::to_string(++command_counter_));
  c.kind(kind);
  c.mode(cabin::MODE_OFF);
  c.maintenance(cabin::MAINT_ZERO_CHECK);
  c.issued_ms(now_ms);
  c.valid_until_ms(now_ms + config_.command_valid_ms);
  // An unused profile must still validate on the seat's side.
  cabin::PassengerProfile none;
  none.passenger_id("-");
  c.profile(none);
  return c;
}

void Hub::send(cabin::SeatCommand command, std::string_view actor, TimeMs now_ms, Reply& reply) {
  if (std::string why = proto::validate(command); !why.empty()) {
    reply.error = RequestError::kBadRequest;
    reply.message = why;
    return;
  }
  const std::string seat_id = command.seat_id().to_string();
  const std::string command_id = command.command_id().to_string();
  SeatEntry& seat = seats_[seat_id];
  seat.last_command = CommandInfo{command_id, command.kind(), now_ms, std::nullopt, {}};
  open_commands_[command_id] = {seat_id, command.kind()};
  json detail = {{"command_id", command_id}, {"kind", command_name(command.kind())}};
  if (command.kind() == cabin::CMD_START_MAINTENANCE) {
    detail["procedure"] = storage::to_string(to_storage(command.maintenance()));
  }
  if (command.kind() == cabin::CMD_RESET_FAULT)
    detail["faults"] = fault_names(command.fault_mask());
  audit(now_ms, actor, storage::audit_kind::kCommand, seat_id, detail);
  log(Level::kInfo, "command_sent",
      {{"seat", seat_id}, {"command_id", command_id}, {"kind", command_name(command.kind())}});
  reply.result["command_id"] = command_id;
  if (!seat.last || now_ms - seat.last_ms > config_.compliance.silent_after_ms) {
    reply.result["warning"] = "seat " + seat_id +
                              " is silent: it gets the command only if it "
                              "is up within " +
                              std::to_string(config_.command_valid_ms / 1000) + " s";
  }
  reply.output.commands.push_back(std::move(command));
}

storage::Result<std::optional<storage::Profile>> Hub::find_profile(
    const std::string& passenger_id) {
  if (auto it = profiles_.find(passenger_id); it != profiles_.end()) {
    return std::optional<storage::Profile>(it->second);
  }
  storage::Result<storage::Profile> stored = store_.profile(passenger_id);
  if (stored.ok()) {
    profiles_[passenger_id] = *stored;
    return std::optional<storage::Profile>(*stored);
  }
  if (stored.code() == storage::ErrorCode::kNotFound) {
    return std::optional<storage::Profile>();
  }
  return stored.error();
}

Reply Hub::assign_passenger(std::string_view seat_id, std::string_view passenger_id,
                            std::optional<std::string> ideal_model,
                            std::optional<double> lumbar_preference, std::string_view actor,
                            TimeMs now_ms) {
  if (auto bad = check_seat(seat_id)) return std::move(*bad);
  if (!proto::is_valid_token(passenger_id) || passenger_id.size() > cabin::PASSENGER_ID_MAX) {
    return failure(RequestError::kBadRequest,
                   "passenger id '" + std::string(passenger_id) + "' must be 1.." +
                       std::to_string(cabin::PASSENGER_ID_MAX) +
                       " printable characters without spaces (a pseudonym, never a name)");
  }
  std::optional<storage::IdealModel> model;
  if (ideal_model) {
    auto parsed = storage::parse_ideal_model(*ideal_model);
    if (!parsed.ok()) {
      return failure(RequestError::kBadRequest,
                     "ideal model '" + *ideal_model + "' is not zenk or mergl");
    }
    model = *parsed;
  }
  if (lumbar_preference && !(std::isfinite(*lumbar_preference) && *lumbar_preference >= -1.0 &&
                             *lumbar_preference <= 1.0)) {
    return failure(RequestError::kBadRequest, "lumbar preference must be in [-1, 1]");
  }
  const std::string pid(passenger_id);
  auto found = find_profile(pid);
  if (!found.ok()) return failure(RequestError::kStorage, found.error().message);
  const bool is_new = !found->has_value();
  storage::Profile profile =
      is_new ? storage::Profile{pid, storage::IdealModel::kZenk, 0.0, "{}", now_ms} : **found;
  bool changed = is_new;
  if (model && *model != profile.ideal_model) {
    profile.ideal_model = *model;
    changed = true;
  }
  if (lumbar_preference && *lumbar_preference != profile.lumbar_preference) {
    profile.lumbar_preference = *lumbar_preference;
    changed = true;
  }
  if (changed) {
    profile.updated_ms = std::max(profile.updated_ms, now_ms);
    profiles_[pid] = profile;
    writes_.push_back(profile);
  }
  const PassengerProfile core = to_core(profile);
  cabin::SeatCommand command =
      new_command(std::string(seat_id), cabin::CMD_ASSIGN_PASSENGER, now_ms);
  command.profile(to_idl(core));
  Reply reply;
  send(std::move(command), actor, now_ms, reply);
  if (!reply.ok()) return reply;
  seats_[std::string(seat_id)].assigned_passenger = pid;
  audit(now_ms, actor, storage::audit_kind::kAssign, std::string(seat_id),
        {{"passenger", pid},
         {"command_id", reply.result["command_id"]},
         {"new_profile", is_new},
         {"has_learned", core.has_learned}});
  reply.result["seat"] = seat_id;
  reply.result["profile"] = profile_json(core);
  reply.result["new_profile"] = is_new;
  flush(now_ms, reply.output, false);
  return reply;
}

Reply Hub::clear_passenger(std::string_view seat_id, std::string_view actor, TimeMs now_ms) {
  if (auto bad = check_seat(seat_id)) return std::move(*bad);
  Reply reply;
  send(new_command(std::string(seat_id), cabin::CMD_CLEAR_PASSENGER, now_ms), actor, now_ms, reply);
  if (!reply.ok()) return reply;
  SeatEntry& seat = seats_[std::string(seat_id)];
  audit(now_ms, actor, storage::audit_kind::kAssign, std::string(seat_id),
        {{"cleared", seat.assigned_passenger}, {"command_id", reply.result["command_id"]}});
  seat.assigned_passenger.clear();
  reply.result["seat"] = seat_id;
  flush(now_ms, reply.output, false);
  return reply;
}

Reply Hub::start_maintenance(std::string_view seat_id, std::string_view kind,
                             std::string_view actor, TimeMs now_ms) {
  if (auto bad = check_seat(seat_id)) return std::move(*bad);
  const std::optional<cabin::MaintenanceKind> procedure = parse_procedure(kind);
  if (!procedure) {
    return failure(RequestError::kBadRequest, "unknown procedure '" + std::string(kind) +
                                                  "' (recalibrate, normalize, precondition, zero)");
  }
  if (fsm_.lockout().active) {
    return failure(RequestError::kRefused, "the cabin is locked out (" +
                                               std::string(to_string(fsm_.lockout().reason)) +
                                               "): maintenance waits until the lockout ends");
  }
  cabin::SeatCommand command =
      new_command(std::string(seat_id), cabin::CMD_START_MAINTENANCE, now_ms);
  command.maintenance(*procedure);
  Reply reply;
  send(std::move(command), actor, now_ms, reply);
  reply.result["seat"] = seat_id;
  reply.result["procedure"] = storage::to_string(to_storage(*procedure));
  flush(now_ms, reply.output, false);
  return reply;
}

Reply Hub::reset_faults(std::string_view seat_id, std::string_view actor, TimeMs now_ms) {
  if (auto bad = check_seat(seat_id)) return std::move(*bad);
  auto it = seats_.find(seat_id);
  const std::uint32_t mask = it != seats_.end() && it->second.last
                                 ? it->second.last->latched_faults() | it->second.last->faults()
                                 : 0U;
  if (mask == 0) {
    return failure(RequestError::kRefused,
                   "seat " + std::string(seat_id) + " reports no faults to reset");
  }
  cabin::SeatCommand command = new_command(std::string(seat_id), cabin::CMD_RESET_FAULT, now_ms);
  command.fault_mask(mask);
  Reply reply;
  send(std::move(command), actor, now_ms, reply);
  reply.result["seat"] = seat_id;
  reply.result["faults"] = fault_names(mask);
  flush(now_ms, reply.output, false);
  return reply;
}

Reply Hub::reset_depressurization(std::string_view actor, TimeMs now_ms) {
  if (!depressurization_.state().latched) {
    return failure(RequestError::kRefused, "no depressurization is latched");
  }
  if (Outcome o = depressurization_.reset(now_ms); !o) {
    return failure(RequestError::kRefused, o.error);
  }
  Reply reply;
  audit(now_ms, actor, storage::audit_kind::kAck, std::nullopt, {{"depressurization", "reset"}});
  log(Level::kInfo, "depressurization_reset", {{"by", std::string(actor)}});
  reply.result = {{"depressurized", false}};
  if (fsm_.crew_demand() == LockoutReason::kEmergency) {
    reply.result["note"] = "the emergency lockout stays until `lockout off`";
  }
  flush(now_ms, reply.output, false);
  maybe_publish(now_ms, reply.output);
  return reply;
}

void Hub::deboard(std::string_view actor, TimeMs now_ms) {
  for (auto& [id, seat] : seats_) {
    std::string pid = seat.last ? seat.last->passenger_id().to_string() : std::string();
    if (pid.empty()) pid = seat.assigned_passenger;
    seat.assigned_passenger.clear();
    if (pid.empty()) continue;
    auto found = find_profile(pid);
    if (!found.ok()) {
      log(Level::kError, "profile_unreadable",
          {{"passenger", pid}, {"error", found.error().message}});
      continue;
    }
    storage::Profile profile =
        found->has_value() ? **found
                           : storage::Profile{pid, storage::IdealModel::kZenk, 0.0, "{}", now_ms};
    LearnedSettings learned;
    if (seat.last) {
      learned.air_spring_kpa = {seat.last->learned_air_spring_kpa()[0],
                                seat.last->learned_air_spring_kpa()[1]};
      learned.auto_mode_s = seat.last->auto_mode_s();
    }
    const MergeResult merged = merge_learned(to_core(profile), learned, now_ms, config_.profiles);
    json detail = {{"passenger", pid}, {"merged", merged.merged}};
    if (merged.merged) {
      storage::Profile updated = to_store(merged.profile);
      profiles_[pid] = updated;
      writes_.push_back(updated);
      detail["learned_air_spring_kpa"] = merged.profile.learned_air_spring_kpa;
      detail["flights_learned"] = merged.profile.flights_learned;
    } else {
      detail["note"] = merged.note;
    }
    log(Level::kInfo, "deboard", detail);
    audit(now_ms, actor, storage::audit_kind::kDeboard, id, detail);
  }
}

// ---- views and the control protocol --------------------------------------------------------

json Hub::status(TimeMs now_ms) const {
  const LockoutState& l = fsm_.lockout();
  const ComplianceReport report = compliance_.report(now_ms);
  std::map<std::string, SeatCompliance, std::less<>> compliance;
  for (SeatCompliance& c : compliance_.seats(now_ms)) compliance.emplace(c.seat_id, std::move(c));
  const std::vector<std::string> drifting = aggregator_.drifting_seats();
  const DepressurizationState& d = depressurization_.state();
  json cabin = {{"pressure_valid", estimate_.valid},
                {"seats_used", estimate_.seats_used},
                {"seats_rejected", estimate_.seats_rejected},
                {"depressurized", d.latched},
                {"depressurization_cause", to_string(d.cause)}};
  if (estimate_.valid) {
    cabin["pressure_kpa"] = estimate_.pressure_kpa;
    cabin["altitude_ft"] = estimate_.altitude_ft;
    cabin["climb_fpm"] = d.climb_rate_fpm;
  }
  json seats = json::array();
  std::set<std::string, SeatOrder> ids;
  for (const auto& [id, seat] : seats_) ids.insert(id);
  for (const std::string& id : seats_in_db_) ids.insert(id);
  for (const std::string& id : ids) {
    json s = {{"seat", id}};
    auto it = seats_.find(id);
    const SeatEntry* seat = it == seats_.end() ? nullptr : &it->second;
    const auto c = compliance.find(id);
    if (seat == nullptr || !seat->last) {
      s["heard"] = false;
      s["silent"] = true;
      s["compliant"] = false;
      s["acknowledged"] = false;
      s["pending_ms"] = c != compliance.end() ? c->second.pending_ms : 0;
    } else {
      const cabin::SeatStatus& st = *seat->last;
      s["heard"] = true;
      s["mode"] = mode_name(st.mode());
      s["silent"] = c != compliance.end() && c->second.silent;
      s["acknowledged"] = c != compliance.end() && c->second.acknowledged;
      s["compliant"] = c != compliance.end() && c->second.compliant;
      s["pending_ms"] = c != compliance.end() ? c->second.pending_ms : 0;
      if (c != compliance.end() && c->second.ack_latency_ms) {
        s["ack_latency_ms"] = *c->second.ack_latency_ms;
      }
      s["acked_lockout_seq"] = st.acked_lockout_seq();
      s["faults"] = fault_names(st.faults());
      s["latched_faults"] = fault_names(st.latched_faults());
      s["passenger"] = st.passenger_id().to_string();
      s["occupied"] = st.occupied();
      s["last_heard_ms_ago"] = now_ms - seat->last_ms;
      if (st.seat_cabin_pressure_valid()) s["cabin_pressure_kpa"] = st.seat_cabin_pressure_kpa();
    }
    s["drifting"] = std::find(drifting.begin(), drifting.end(), id) != drifting.end();
    if (seat != nullptr) {
      s["assigned_passenger"] = seat->assigned_passenger;
      if (seat->last_command) {
        json cmd = {{"command_id", seat->last_command->command_id},
                    {"kind", command_name(seat->last_command->kind)},
                    {"issued_ms", seat->last_command->issued_ms}};
        if (seat->last_command->ok) {
          cmd["ok"] = *seat->last_command->ok;
          cmd["message"] = seat->last_command->message;
        }
        s["last_command"] = cmd;
      }
    }
    seats.push_back(std::move(s));
  }
  json counters = {{"statuses", counters_.statuses},
                   {"records", counters_.records},
                   {"results", counters_.results},
                   {"rejected", counters_.rejected},
                   {"records_stored", counters_.records_stored},
                   {"records_duplicate", counters_.records_duplicate},
                   {"records_refused", counters_.records_refused},
                   {"calibrations", counters_.calibrations},
                   {"calibrations_stored", counters_.calibrations_stored},
                   {"calibrations_duplicate", counters_.calibrations_duplicate},
                   {"calibrations_refused", counters_.calibrations_refused},
                   {"calibration_requests", counters_.calibration_requests},
                   {"calibrations_restored", counters_.calibrations_restored},
                   {"write_retries", counters_.write_retries},
                   {"write_failures", counters_.write_failures},
                   {"pending_writes", writes_.size()}};
  if (!counters_.last_rejection.empty()) counters["last_rejection"] = counters_.last_rejection;
  return {{"hub_time_ms", now_ms},
          {"phase", to_string(fsm_.phase())},
          {"phase_since_ms", fsm_.phase_since_ms()},
          {"lockout",
           {{"active", l.active},
            {"reason", to_string(l.reason)},
            {"crew_demand", to_string(fsm_.crew_demand())},
            {"seq", l.seq},
            {"since_ms", l.since_ms},
            {"seats", report.seats},
            {"acknowledged", report.acknowledged},
            {"compliant", report.compliant},
            {"all_compliant", report.all_compliant()},
            {"longest_pending_ms", report.longest_pending_ms}}},
          {"cabin", cabin},
          {"seats", seats},
          {"counters", counters}};
}

Reply Hub::handle_request(const json& request, TimeMs now_ms) {
  if (!request.is_object()) return failure(RequestError::kBadRequest, "a request is a JSON object");
  auto text = [&](const char* key, bool required, std::string& out) -> std::optional<Reply> {
    auto it = request.find(key);
    if (it == request.end()) {
      if (!required) return std::nullopt;
      return failure(RequestError::kBadRequest, std::string("missing \"") + key + "\"");
    }
    if (!it->is_string()) {
      return failure(RequestError::kBadRequest, std::string("\"") + key + "\" must be a string");
    }
    out = it->get<std::string>();
    return std::nullopt;
  };
  auto only = [&](std::initializer_list<std::string_view> keys) -> std::optional<Reply> {
    for (const auto& [key, unused] : request.items()) {
      if (key == "cmd" || key == "actor" || key == "id") continue;
      if (std::find(keys.begin(), keys.end(), key) == keys.end()) {
        return failure(RequestError::kBadRequest, "unknown key \"" + key + "\" in this request");
      }
    }
    return std::nullopt;
  };
  std::string cmd;
  std::string actor = "crew";
  if (auto bad = text("cmd", true, cmd)) return std::move(*bad);
  if (auto bad = text("actor", false, actor)) return std::move(*bad);
  if (actor.empty() || actor.size() > 128 || !proto::is_valid_token(actor)) {
    return failure(RequestError::kBadRequest, "actor must be 1..128 characters without spaces");
  }
  std::string seat;
  if (cmd == "status") {
    if (auto bad = only({})) return std::move(*bad);
    Reply r;
    r.result = status(now_ms);
    return r;
  }
  if (cmd == "phase") {
    std::string phase;
    if (auto bad = only({"phase"})) return std::move(*bad);
    if (auto bad = text("phase", true, phase)) return std::move(*bad);
    return request_phase(phase, actor, now_ms);
  }
  if (cmd == "lockout") {
    if (auto bad = only({"on", "reason"})) return std::move(*bad);
    auto on = request.find("on");
    if (on == request.end() || !on->is_boolean()) {
      return failure(RequestError::kBadRequest, "\"on\" must be true or false");
    }
    std::string reason;
    if (auto bad = text("reason", on->get<bool>(), reason)) return std::move(*bad);
    return request_lockout(on->get<bool>(), reason, actor, now_ms);
  }
  if (cmd == "assign") {
    if (auto bad = only({"seat", "passenger", "model", "lumbar"})) return std::move(*bad);
    std::string passenger;
    std::string model;
    if (auto bad = text("seat", true, seat)) return std::move(*bad);
    if (auto bad = text("passenger", true, passenger)) return std::move(*bad);
    if (auto bad = text("model", false, model)) return std::move(*bad);
    std::optional<double> lumbar;
    if (auto it = request.find("lumbar"); it != request.end()) {
      if (!it->is_number())
        return failure(RequestError::kBadRequest, "\"lumbar\" must be a number");
      lumbar = it->get<double>();
    }
    return assign_passenger(seat, passenger,
                            model.empty() ? std::nullopt : std::optional<std::string>(model),
                            lumbar, actor, now_ms);
  }
  if (cmd == "clear" || cmd == "reset") {
    if (auto bad = only({"seat"})) return std::move(*bad);
    if (auto bad = text("seat", true, seat)) return std::move(*bad);
    return cmd == "clear" ? clear_passenger(seat, actor, now_ms)
                          : reset_faults(seat, actor, now_ms);
  }
  if (cmd == "maintain") {
    std::string kind;
    if (auto bad = only({"seat", "kind"})) return std::move(*bad);
    if (auto bad = text("seat", true, seat)) return std::move(*bad);
    if (auto bad = text("kind", true, kind)) return std::move(*bad);
    return start_maintenance(seat, kind, actor, now_ms);
  }
  if (cmd == "reset_depressurization") {
    if (auto bad = only({})) return std::move(*bad);
    return reset_depressurization(actor, now_ms);
  }
  return failure(RequestError::kBadRequest,
                 "unknown cmd \"" + cmd +
                     "\" (status, phase, lockout, assign, clear, maintain, reset, "
                     "reset_depressurization)");
}

}  // namespace cabin_hub
