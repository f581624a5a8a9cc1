#include "dds_idl.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "proto/samples.hpp"
#include "proto/validate.hpp"

namespace seat_agent::dds_link {
using nlohmann::json;

namespace {

std::vector<std::string> split_names(const std::string& names) {
  std::vector<std::string> out;
  std::stringstream in(names);
  std::string name;
  while (std::getline(in, name, ',')) {
    if (!name.empty()) out.push_back(name);
  }
  return out;
}

std::string field_text(const AgentEvent& e, std::string_view key) {
  const FieldValue* v = e.field(key);
  if (v == nullptr) return {};
  if (const auto* s = std::get_if<std::string>(v)) return *s;
  return {};
}

}  // namespace

float clamped(double value, double lo, double hi) {
  if (!std::isfinite(value)) return static_cast<float>(lo);
  return static_cast<float>(std::clamp(value, lo, hi));
}

std::string bounded(std::string text, std::size_t max) {
  if (text.size() > max) text.resize(max);
  for (char& c : text) {
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  }
  return text;
}

safety::LockoutReason from_idl(cabin::LockoutReason reason) {
  switch (reason) {
    case cabin::LOCKOUT_NONE:
      return safety::LockoutReason::kNone;
    case cabin::LOCKOUT_TAXI:
      return safety::LockoutReason::kTaxi;
    case cabin::LOCKOUT_TAKEOFF:
      return safety::LockoutReason::kTakeoff;
    case cabin::LOCKOUT_LANDING:
      return safety::LockoutReason::kLanding;
    case cabin::LOCKOUT_TURBULENCE:
      return safety::LockoutReason::kTurbulence;
    case cabin::LOCKOUT_EMERGENCY:
      return safety::LockoutReason::kEmergency;
    case cabin::LOCKOUT_CREW:
      return safety::LockoutReason::kCrew;
  }
  return safety::LockoutReason::kUnknown;
}

std::optional<MaintenanceKind> from_idl(cabin::MaintenanceKind kind) {
  switch (kind) {
    case cabin::MAINT_PRECONDITION:
      return MaintenanceKind::kPreconditioning;
    case cabin::MAINT_NORMALIZE:
      return MaintenanceKind::kNormalization;
    case cabin::MAINT_RECALIBRATE:
      return MaintenanceKind::kRecalibration;
    case cabin::MAINT_ZERO_CHECK:
      return MaintenanceKind::kZeroCheck;
    case cabin::MAINT_FAULT:
    case cabin::MAINT_FINDING:
      break;
  }
  return std::nullopt;
}

cabin::MaintenanceKind to_idl(MaintenanceKind kind) {
  switch (kind) {
    case MaintenanceKind::kPreconditioning:
      return cabin::MAINT_PRECONDITION;
    case MaintenanceKind::kNormalization:
      return cabin::MAINT_NORMALIZE;
    case MaintenanceKind::kRecalibration:
      return cabin::MAINT_RECALIBRATE;
    case MaintenanceKind::kZeroCheck:
      return cabin::MAINT_ZERO_CHECK;
  }
  return cabin::MAINT_ZERO_CHECK;
}

std::string maintenance_name(cabin::MaintenanceKind kind) {
  switch (kind) {
    case cabin::MAINT_PRECONDITION:
      return "precondition";
    case cabin::MAINT_NORMALIZE:
      return "normalize";
    case cabin::MAINT_RECALIBRATE:
      return "recalibrate";
    case cabin::MAINT_ZERO_CHECK:
      return "zero_check";
    case cabin::MAINT_FAULT:
      return "fault";
    case cabin::MAINT_FINDING:
      return "finding";
  }
  return "unknown";
}

std::uint32_t to_idl_faults(std::uint32_t faults) {
  std::uint32_t out = 0;
  const auto map = [&](std::uint32_t mask, std::uint32_t bit) {
    if ((faults & mask) != 0) out |= bit;
  };
  map(safety::kFaultDepressurization, cabin::FAULT_DEPRESSURIZATION);
  map(safety::kFaultOvervoltage, cabin::FAULT_SUPPLY_OVERVOLTAGE);
  map(safety::kFaultEmergencyStop, cabin::FAULT_EMERGENCY_STOP);
  map(safety::kFaultStaleMat | safety::kFaultStalePneumatics | safety::kFaultBoardNotAnswering,
      cabin::FAULT_BOARD_LINK);
  map(safety::kFaultBoardWatchdog, cabin::FAULT_BOARD_WATCHDOG);
  map(safety::kFaultOverpressure1 | safety::kFaultOverpressure2,
      cabin::FAULT_AIR_SPRING_OVERPRESSURE);
  map(safety::kFaultVentNoFall1 | safety::kFaultVentNoFall2 | safety::kFaultCabinSensorRange |
          safety::kFaultCabinSensorStuck,
      cabin::FAULT_PNEUMATIC_SENSOR);
  map(safety::kFaultMatSensor, cabin::FAULT_MAT_SENSOR);
  map(safety::kFaultCalibration, cabin::FAULT_CALIBRATION);
  map(safety::kFaultLeak1 | safety::kFaultLeak2 | safety::kFaultFillNoRise1 |
          safety::kFaultFillNoRise2,
      cabin::FAULT_LEAK);
  return out;
}

cabin::SeatMode seat_mode(const AgentStatus& s) {
  if ((s.faults & safety::kLatchedFaults) != 0) return cabin::MODE_SAFE;
  switch (s.safety_state) {
    case safety::SafetyState::kLockout:
      return cabin::MODE_LOCKED;
    case safety::SafetyState::kNormal:
      break;
    default:
      return cabin::MODE_SAFE;
  }
  if (s.maintenance.running) return cabin::MODE_MAINTENANCE;
  switch (s.mode) {
    case ControlMode::kOff:
      return cabin::MODE_OFF;
    case ControlMode::kManual:
      return cabin::MODE_MANUAL;
    case ControlMode::kAuto:
    case ControlMode::kThesisP:
      return cabin::MODE_AUTO;
  }
  return cabin::MODE_OFF;
}

AgentRequest lockout_request(const cabin::CabinState& s) {
  AgentRequest r;
  r.kind = AgentRequest::Kind::kLockout;
  r.active = s.lockout_active();
  r.reason = s.lockout_active() ? from_idl(s.lockout_reason()) : safety::LockoutReason::kNone;
  if (r.active && r.reason == safety::LockoutReason::kNone) r.reason = safety::LockoutReason::kCrew;
  r.seq = s.lockout_seq();
  r.hub_depressurized = s.depressurized();
  return r;
}

PassengerPreference preference_of(const cabin::PassengerProfile& p) {
  PassengerPreference preference;
  preference.ideal = p.ideal_model() == cabin::IDEAL_MERGL ? IdealModel::kMergl : IdealModel::kZenk;
  preference.lumbar_preference = p.lumbar_preference();
  if (p.has_learned()) {
    preference.learned_gauge_kpa =
        std::array<double, 2>{p.learned_air_spring_kpa()[0], p.learned_air_spring_kpa()[1]};
  }
  return preference;
}

AgentRequest restore_request(const cabin::CalibrationRestore& m) {
  AgentRequest r;
  r.kind = AgentRequest::Kind::kRestoreCalibration;
  r.calibration.set_id = m.set_id().to_string();
  r.calibration.version = m.version();
  r.calibration.created_ms = m.created_ms();
  r.calibration.json_text = m.calibration_json().to_string();
  return r;
}

std::optional<cabin::SeatPressureMap> map_sample(const std::string& seat_id, const PressureMap& p) {
  if (p.rows <= 0 || p.cols <= 0 ||
      static_cast<std::size_t>(p.rows * p.cols) > cabin::MAP_CELLS_MAX ||
      p.grid_sensor.size() != static_cast<std::size_t>(p.rows * p.cols)) {
    return std::nullopt;
  }
  cabin::SeatPressureMap m;
  m.seat_id(seat_id);
  m.rows(static_cast<std::uint16_t>(p.rows));
  m.cols(static_cast<std::uint16_t>(p.cols));
  std::vector<float> cells;
  cells.reserve(static_cast<std::size_t>(p.rows * p.cols));
  for (int r = 0; r < p.rows; ++r) {
    for (int c = 0; c < p.cols; ++c) {
      cells.push_back(clamped(p.grid_kpa(r, c), 0.0, proto::kContactPressureMaxKpa));
    }
  }
  m.pressure_kpa(cells);
  m.agent_time_ms(proto::wall_clock_ms());
  return m;
}

std::optional<std::string> latched_names(const AgentEvent& e) {
  const std::vector<std::string> set = split_names(field_text(e, "set"));
  if (set.empty()) return std::nullopt;
  const std::vector<std::string> latched = split_names(safety::fault_names(safety::kLatchedFaults));
  std::string names;
  for (const auto& name : set) {
    if (std::find(latched.begin(), latched.end(), name) != latched.end()) {
      names += (names.empty() ? "" : ",") + name;
    }
  }
  if (names.empty()) return std::nullopt;
  return names;
}

cabin::MaintenanceRecord fault_record(const AgentEvent& e, const std::string& names,
                                      const std::string& seat_id, const std::string& record_id,
                                      std::int64_t now_ms) {
  const std::string cause = field_text(e, "cause");
  cabin::MaintenanceRecord r;
  r.seat_id(seat_id);
  r.record_id(record_id);
  r.kind(cabin::MAINT_FAULT);
  r.started_ms(now_ms);
  r.finished_ms(now_ms);
  r.duration_ms(0);
  r.passed(false);
  r.summary(
      bounded("fault latched: " + names + (cause.empty() ? "" : ": " + cause), cabin::SUMMARY_MAX));
  const json details = {{"faults", names},
                        {"all_faults", field_text(e, "faults")},
                        {"from", field_text(e, "from")},
                        {"to", field_text(e, "to")},
                        {"cause", cause},
                        {"agent_t_ms", e.t_ms}};
  r.details_json(bounded(details.dump(-1, ' ', false, json::error_handler_t::replace),
                         cabin::DETAILS_JSON_MAX));
  return r;
}

cabin::MaintenanceRecord outbox_damage_record(const OutboxDamage& damage,
                                              const std::string& outbox_path,
                                              const std::string& seat_id,
                                              const std::string& record_id, std::int64_t now_ms) {
  cabin::MaintenanceRecord r;
  r.seat_id(seat_id);
  r.record_id(record_id);
  r.kind(cabin::MAINT_FINDING);
  r.started_ms(now_ms);
  r.finished_ms(now_ms);
  r.duration_ms(0);
  r.passed(false);
  r.summary(bounded("damaged outbox: " + damage.what, cabin::SUMMARY_MAX));
  const json details = {{"finding", "outbox_damaged"},
                        {"outbox", outbox_path},
                        {"kept_as", damage.kept_as},
                        {"entries_dropped", damage.dropped},
                        {"what", damage.what}};
  r.details_json(bounded(details.dump(-1, ' ', false, json::error_handler_t::replace),
                         cabin::DETAILS_JSON_MAX));
  return r;
}

cabin::MaintenanceRecord procedure_record(const MaintenanceRecord& rec, const std::string& seat_id,
                                          const std::string& record_id, std::int64_t now_ms) {
  const double duration = std::max(0.0, rec.duration_ms());
  cabin::MaintenanceRecord r;
  r.seat_id(seat_id);
  r.record_id(record_id);
  r.kind(to_idl(rec.kind));
  r.finished_ms(now_ms);
  r.started_ms(now_ms - static_cast<std::int64_t>(std::llround(duration)));
  r.duration_ms(static_cast<std::uint32_t>(std::min(duration, 4.0e9)));
  r.passed(rec.passed);
  r.summary(bounded(rec.summary, cabin::SUMMARY_MAX));
  r.details_json(rec.to_json_text_within(cabin::DETAILS_JSON_MAX));
  return r;
}

std::string calibration_set_id(const std::string& record_id) { return record_id + "-cal"; }

std::variant<cabin::CalibrationSetMsg, std::string> calibration_set(const CalibrationSet& cal,
                                                                    const std::string& seat_id,
                                                                    const std::string& record_id,
                                                                    std::int64_t now_ms) {
  const std::string set_id = calibration_set_id(record_id);
  const std::string text = json::parse(cal.to_json_text()).dump();
  if (set_id.size() > cabin::RECORD_ID_MAX) return "the id is longer than RECORD_ID_MAX";
  if (text.size() >= cabin::CALIBRATION_JSON_MAX) {
    return std::to_string(text.size()) + " bytes of JSON, CALIBRATION_JSON_MAX is " +
           std::to_string(cabin::CALIBRATION_JSON_MAX);
  }
  cabin::CalibrationSetMsg m;
  m.seat_id(seat_id);
  m.set_id(set_id);
  m.record_id(record_id);
  m.format_version(static_cast<std::uint16_t>(CalibrationSet::kFormatVersion));
  m.mat_name(bounded(cal.mat_name, cabin::MAT_NAME_MAX));
  m.created_ms(now_ms);
  m.calibration_json(text);
  if (std::string why = proto::validate(m); !why.empty()) return why;
  return m;
}

}  // namespace seat_agent::dds_link
