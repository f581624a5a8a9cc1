#include "proto/validate.hpp"

#include <cctype>
#include <cmath>
#include <sstream>

namespace proto {
namespace {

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

  Check& time(std::string_view field, long long ms) {
    return that(ms >= 0, std::string(field) + " = " + std::to_string(ms) + " ms is negative");
  }

  std::string result() const { return error_.empty() ? std::string{} : prefix_ + ": " + error_; }

 private:
  std::string prefix_;
  std::string error_;
};

bool printable(std::string_view text) {
  for (unsigned char c : text) {
    if (c < 0x20 || c == 0x7f) return false;
  }
  return true;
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
      .that(m.valid_until_ms() >= m.issued_ms(), "valid_until_ms is before issued_ms");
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
