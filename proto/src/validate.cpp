#include "proto/validate.hpp"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "common/unit_serial.hpp"

namespace proto {
namespace {

bool printable(std::string_view text) {
  for (unsigned char c : text) {
    if (c < 0x20 || c == 0x7f) return false;
  }
  return true;
}

// Collects the first problem found; every check is a no-op once one is found.
class Check {
 public:
  Check(std::string_view type, std::string_view who) {
    prefix_ = std::string(type);
    if (!who.empty()) prefix_ += " " + std::string(who);
  }

  Check& range(std::string_view field, double value, double lo, double hi, std::string_view unit) {
    if (!error_.empty()) return *this;
    std::ostringstream out;
    if (!std::isfinite(value)) {
      out << field << " = " << value << unit << " is not a finite number";
    } else if (value < lo || value > hi) {
      out << field << " = " << value << unit << " is outside [" << lo << ", " << hi << "]" << unit;
    } else {
      return *this;
    }
    error_ = out.str();
    return *this;
  }

  template <typename Array>
  Check& each(std::string_view field, const Array& values, double lo, double hi,
              std::string_view unit) {
    for (std::size_t i = 0; i < values.size(); ++i) {
      range(std::string(field) + "[" + std::to_string(i) + "]", values[i], lo, hi, unit);
    }
    return *this;
  }

  Check& that(bool ok, std::string_view what) {
    if (error_.empty() && !ok) error_ = std::string(what);
    return *this;
  }

  template <typename Enum>
  Check& enumerator(std::string_view field, Enum value, Enum last) {
    const auto v = static_cast<unsigned long>(value);
    return that(v <= static_cast<unsigned long>(last),
                std::string(field) + " = " + std::to_string(v) + " is not a known value");
  }

  Check& seat_id(std::string_view id) {
    return that(is_valid_seat_id(id), "seat_id '" + std::string(id) + "' is not a seat id");
  }

  Check& token(std::string_view field, std::string_view value) {
    return that(is_valid_token(value), std::string(field) + " '" + std::string(value) +
                                           "' is empty or has spaces or control characters");
  }

  // A name for people (a mat's): 1.. printable characters, spaces allowed.
  Check& name(std::string_view field, std::string_view value) {
    return that(!value.empty() && printable(value), std::string(field) + " '" + std::string(value) +
                                                        "' is empty or has control characters");
  }

  Check& time(std::string_view field, long long ms) {
    return that(ms >= 0, std::string(field) + " = " + std::to_string(ms) + " ms is negative");
  }

  std::string result() const { return error_.empty() ? std::string{} : prefix_ + ": " + error_; }

 private:
  std::string prefix_;
  std::string error_;
};

// A seat-calibration document nests four levels (sensors[i].gains[k]); anything deeper is not
// one, and the bound keeps the walk below short on a Fast DDS thread's stack.
constexpr int kMaxCalibrationJsonDepth = 8;

// The first null, non-finite number or too-deep nesting in a JSON value, with its path
// ("sensors[3].gains[1] is null"), or nothing.
std::optional<std::string> first_non_finite(const nlohmann::json& j, const std::string& path,
                                            int depth) {
  if (j.is_null()) return path + " is null";
  if (j.is_number_float() && !std::isfinite(j.get<double>())) {
    return path + " is not a finite number";
  }
  if (!j.is_structured()) return std::nullopt;
  if (depth >= kMaxCalibrationJsonDepth) {
    return path + " nests deeper than " + std::to_string(kMaxCalibrationJsonDepth) + " levels";
  }
  if (j.is_object()) {
    for (const auto& [key, value] : j.items()) {
      if (auto bad = first_non_finite(value, path.empty() ? key : path + "." + key, depth + 1)) {
        return bad;
      }
    }
  } else {
    for (std::size_t i = 0; i < j.size(); ++i) {
      if (auto bad = first_non_finite(j[i], path + "[" + std::to_string(i) + "]", depth + 1)) {
        return bad;
      }
    }
  }
  return std::nullopt;
}

}  // namespace

// The cabin's one seat-id rule, the same as storage::validate_seat_id's (a test checks they
// agree): a row 1..999 without a leading zero and a seat letter A..K, e.g. "12C", "101K".
bool is_valid_seat_id(std::string_view id) {
  if (id.size() < 2 || id.size() > 4) return false;
  const char letter = id.back();
  if (letter < 'A' || letter > 'K') return false;
  const std::string_view row = id.substr(0, id.size() - 1);
  if (row.front() == '0') return false;
  for (unsigned char c : row) {
    if (!std::isdigit(c)) return false;
  }
  return true;
}

bool is_valid_token(std::string_view id) {
  if (id.empty() || id.size() > cabin::SUMMARY_MAX) return false;
  for (unsigned char c : id) {
    if (c <= 0x20 || c == 0x7f) return false;
  }
  return true;
}

std::string validate(const cabin::CabinState& m) {
  Check c("CabinState", "");
  c.that(m.proto_version() == cabin::CABIN_PROTO_VERSION,
         "proto_version " + std::to_string(m.proto_version()) + " is not " +
             std::to_string(cabin::CABIN_PROTO_VERSION))
      .enumerator("phase", m.phase(), cabin::PHASE_DEBOARDING)
      .enumerator("lockout_reason", m.lockout_reason(), cabin::LOCKOUT_CREW)
      .that(m.lockout_active() == (m.lockout_reason() != cabin::LOCKOUT_NONE),
            "lockout_active and lockout_reason disagree")
      .that((m.hub_alarms() & ~cabin::HUB_ALARM_ALL) == 0,
            "hub_alarms has unknown bits " + std::to_string(m.hub_alarms() & ~cabin::HUB_ALARM_ALL))
      .time("hub_time_ms", m.hub_time_ms());
  if (m.cabin_pressure_valid()) {
    c.range("cabin_pressure_kpa", m.cabin_pressure_kpa(), kCabinPressureMinKpa,
            kCabinPressureMaxKpa, " kPa")
        .range("cabin_altitude_ft", m.cabin_altitude_ft(), kCabinAltitudeMinFt, kCabinAltitudeMaxFt,
               " ft")
        .range("cabin_climb_fpm", m.cabin_climb_fpm(), -1e6, 1e6, " ft/min");
  }
  return c.result();
}

std::string validate(const cabin::SeatStatus& m) {
  Check c("SeatStatus", m.seat_id().c_str());
  c.seat_id(m.seat_id().c_str())
      .that(m.proto_version() == cabin::CABIN_PROTO_VERSION,
            "proto_version " + std::to_string(m.proto_version()) + " is not " +
                std::to_string(cabin::CABIN_PROTO_VERSION))
      .enumerator("mode", m.mode(), cabin::MODE_MAINTENANCE)
      .that((m.faults() & ~cabin::FAULT_KNOWN_MASK) == 0, "faults has unknown bits")
      .that((m.latched_faults() & ~cabin::FAULT_KNOWN_MASK) == 0, "latched_faults has unknown bits")
      .each("air_spring_kpa", m.air_spring_kpa(), kAirSpringMinKpa, kAirSpringMaxKpa, " kPa")
      .each("learned_air_spring_kpa", m.learned_air_spring_kpa(), 0.0, kAirSpringSettableMaxKpa,
            " kPa")
      .range("brd_pct", m.brd_pct(), 0.0, 1e4, " %")
      .range("peak_kpa", m.peak_kpa(), 0.0, kContactPressureMaxKpa, " kPa")
      .range("contact_area_m2", m.contact_area_m2(), 0.0, 10.0, " m^2")
      .each("region_share", m.region_share(), 0.0, 1.0, "")
      .time("agent_time_ms", m.agent_time_ms());
  if (m.seat_cabin_pressure_valid()) {
    c.range("seat_cabin_pressure_kpa", m.seat_cabin_pressure_kpa(), kCabinPressureMinKpa,
            kCabinPressureMaxKpa, " kPa");
  }
  if (m.passenger_id().size() != 0) c.token("passenger_id", m.passenger_id().c_str());
  return c.result();
}

std::string validate(const cabin::SeatPressureMap& m) {
  Check c("SeatPressureMap", m.seat_id().c_str());
  const std::size_t cells = static_cast<std::size_t>(m.rows()) * m.cols();
  c.seat_id(m.seat_id().c_str())
      .that(m.rows() > 0 && m.cols() > 0, "rows and cols must be positive")
      .that(cells <= cabin::MAP_CELLS_MAX,
            "rows * cols = " + std::to_string(cells) + " is above MAP_CELLS_MAX")
      .that(m.pressure_kpa().size() == cells,
            "pressure_kpa has " + std::to_string(m.pressure_kpa().size()) +
                " values, not rows * cols = " + std::to_string(cells))
      .each("pressure_kpa", m.pressure_kpa(), 0.0, kContactPressureMaxKpa, " kPa")
      .time("agent_time_ms", m.agent_time_ms());
  return c.result();
}

std::string validate(const cabin::PassengerProfile& m) {
  Check c("PassengerProfile", m.passenger_id().c_str());
  c.token("passenger_id", m.passenger_id().c_str())
      .enumerator("ideal_model", m.ideal_model(), cabin::IDEAL_MERGL)
      .range("lumbar_preference", m.lumbar_preference(), -1.0, 1.0, "")
      .each("learned_air_spring_kpa", m.learned_air_spring_kpa(), 0.0, kAirSpringSettableMaxKpa,
            " kPa")
      .time("updated_ms", m.updated_ms());
  return c.result();
}

std::string validate(const cabin::SeatCommand& m) {
  Check c("SeatCommand", m.command_id().c_str());
  c.seat_id(m.seat_id().c_str())
      .token("command_id", m.command_id().c_str())
      .enumerator("kind", m.kind(), cabin::CMD_RESET_FAULT)
      .time("issued_ms", m.issued_ms())
      .that(m.valid_until_ms() >= m.issued_ms(), "valid_until_ms is before issued_ms")
      // A command without a near expiry could be replayed at any later time. The difference is
      // taken unsigned: any two int64 times, however far apart, without overflow.
      .that(m.valid_until_ms() >= m.issued_ms() &&
                static_cast<std::uint64_t>(m.valid_until_ms()) -
                        static_cast<std::uint64_t>(m.issued_ms()) <=
                    static_cast<std::uint64_t>(kMaxCommandLifetimeMs),
            "valid_until_ms is more than an hour after issued_ms (a command must expire)");
  switch (m.kind()) {
    case cabin::CMD_ASSIGN_PASSENGER:
      if (std::string why = validate(m.profile()); !why.empty()) c.that(false, why);
      break;
    case cabin::CMD_SET_MODE:
      c.that(m.mode() == cabin::MODE_OFF || m.mode() == cabin::MODE_AUTO ||
                 m.mode() == cabin::MODE_MANUAL,
             "mode " + std::to_string(static_cast<unsigned long>(m.mode())) +
                 " cannot be commanded (off, auto or manual only)");
      if (m.mode() == cabin::MODE_MANUAL) {
        c.each("manual_air_spring_kpa", m.manual_air_spring_kpa(), 0.0, kAirSpringSettableMaxKpa,
               " kPa");
      }
      break;
    case cabin::CMD_START_MAINTENANCE:
      c.that(m.maintenance() <= cabin::MAINT_ZERO_CHECK,
             "maintenance " + std::to_string(static_cast<unsigned long>(m.maintenance())) +
                 " is not a procedure a seat can start");
      break;
    case cabin::CMD_RESET_FAULT:
      c.that(m.fault_mask() != 0 && (m.fault_mask() & ~cabin::FAULT_KNOWN_MASK) == 0,
             "fault_mask is empty or has unknown bits");
      break;
    default:
      break;
  }
  return c.result();
}

std::string validate(const cabin::CommandResult& m) {
  Check c("CommandResult", m.command_id().c_str());
  c.seat_id(m.seat_id().c_str())
      .token("command_id", m.command_id().c_str())
      .enumerator("kind", m.kind(), cabin::CMD_RESET_FAULT)
      .that(printable(m.message().c_str()), "message has control characters")
      .time("agent_time_ms", m.agent_time_ms());
  return c.result();
}

std::string validate(const cabin::MaintenanceRecord& m) {
  Check c("MaintenanceRecord", m.record_id().c_str());
  c.seat_id(m.seat_id().c_str())
      .token("record_id", m.record_id().c_str())
      .enumerator("kind", m.kind(), cabin::MAINT_FINDING)
      .time("started_ms", m.started_ms())
      .that(m.finished_ms() >= m.started_ms(), "finished_ms is before started_ms")
      .that(printable(m.summary().c_str()), "summary has control characters");
  const std::string_view details = m.details_json().c_str();
  c.that(details.empty() || (details.front() == '{' && details.back() == '}'),
         "details_json is not a JSON object");
  return c.result();
}

std::string validate(const cabin::MaintenanceAck& m) {
  Check c("MaintenanceAck", m.record_id().c_str());
  c.seat_id(m.seat_id().c_str())
      .token("record_id", m.record_id().c_str())
      .that(printable(m.message().c_str()), "message has control characters")
      .time("hub_time_ms", m.hub_time_ms());
  return c.result();
}

}  // namespace proto

namespace proto {

std::string check_calibration_json(std::string_view json_text, unsigned format_version,
                                   std::string_view mat_name) {
  if (json_text.empty()) return "calibration_json is empty";
  if (json_text.size() >= cabin::CALIBRATION_JSON_MAX) {
    // A bounded string that arrives full was cut when the sender assigned it.
    return "calibration_json has " + std::to_string(json_text.size()) +
           " bytes, at CALIBRATION_JSON_MAX: cut off";
  }
  const nlohmann::json doc = nlohmann::json::parse(json_text, nullptr, false);
  if (doc.is_discarded()) return "calibration_json is not valid JSON";
  if (!doc.is_object()) return "calibration_json is not a JSON object";
  const auto text_field = [&](const char* key) -> std::string {
    const auto it = doc.find(key);
    return it != doc.end() && it->is_string() ? it->get<std::string>() : std::string("(none)");
  };
  if (text_field("format") != "seat-calibration") {
    return "calibration_json: \"format\" is '" + text_field("format") + "', not 'seat-calibration'";
  }
  const auto version = doc.find("version");
  if (version == doc.end() || !version->is_number_unsigned() ||
      version->get<unsigned long long>() != format_version) {
    return "calibration_json: \"version\" is not format_version " + std::to_string(format_version);
  }
  if (text_field("mat") != mat_name) {
    return "calibration_json: \"mat\" is '" + text_field("mat") + "', not mat_name '" +
           std::string(mat_name) + "'";
  }
  for (const char* key : {"load_points_n", "curves", "sensors"}) {
    const auto it = doc.find(key);
    if (it == doc.end() || !it->is_array() || it->empty()) {
      return std::string("calibration_json: \"") + key + "\" is missing or empty";
    }
  }
  if (auto bad = first_non_finite(doc, "", 0)) return "calibration_json: " + *bad;
  return {};
}

std::string validate(const cabin::CalibrationSetMsg& m) {
  Check c("CalibrationSetMsg", m.set_id().c_str());
  c.seat_id(m.seat_id().c_str())
      .token("set_id", m.set_id().c_str())
      .token("record_id", m.record_id().c_str())
      .that(m.format_version() >= 1, "format_version must be 1 or more")
      .name("mat_name", m.mat_name().c_str())
      .time("created_ms", m.created_ms());
  if (std::string why = check_calibration_json(m.calibration_json().c_str(), m.format_version(),
                                               m.mat_name().c_str());
      !why.empty()) {
    c.that(false, why);
  }
  return c.result();
}

std::string validate(const cabin::CalibrationAck& m) {
  Check c("CalibrationAck", m.set_id().c_str());
  c.seat_id(m.seat_id().c_str())
      .token("set_id", m.set_id().c_str())
      .that(!m.stored() || m.version() >= 1, "a stored set has version 1 or more")
      .that(printable(m.message().c_str()), "message has control characters")
      .time("hub_time_ms", m.hub_time_ms());
  return c.result();
}

std::string validate(const cabin::CalibrationRequest& m) {
  Check c("CalibrationRequest", m.seat_id().c_str());
  c.seat_id(m.seat_id().c_str())
      .token("request_id", m.request_id().c_str())
      .name("mat_name", m.mat_name().c_str())
      .time("agent_time_ms", m.agent_time_ms());
  return c.result();
}

std::string validate(const cabin::SeatUnit& m) {
  Check c("SeatUnit", m.seat_id().c_str());
  const std::string why = common::unit_serial_problem(m.unit_serial().c_str());
  c.seat_id(m.seat_id().c_str())
      .that(why.empty(), "unit_serial '" + m.unit_serial().to_string() + "' " + why)
      .name("mat_name", m.mat_name().c_str())
      .time("agent_time_ms", m.agent_time_ms());
  return c.result();
}

std::string validate(const cabin::CalibrationRestore& m) {
  Check c("CalibrationRestore", m.seat_id().c_str());
  c.seat_id(m.seat_id().c_str())
      .token("request_id", m.request_id().c_str())
      .that(printable(m.message().c_str()), "message has control characters")
      .time("hub_time_ms", m.hub_time_ms());
  if (m.found()) {
    c.token("set_id", m.set_id().c_str())
        .that(m.version() >= 1, "version must be 1 or more")
        .that(m.format_version() >= 1, "format_version must be 1 or more")
        .name("mat_name", m.mat_name().c_str())
        .time("created_ms", m.created_ms())
        .time("received_ms", m.received_ms());
    if (std::string why = check_calibration_json(m.calibration_json().c_str(), m.format_version(),
                                                 m.mat_name().c_str());
        !why.empty()) {
      c.that(false, why);
    }
  }
  return c.result();
}

}  // namespace proto
