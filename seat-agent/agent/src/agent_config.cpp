#include "agent/agent_config.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "firmware_bridge/v1_protocol.hpp"
#include "recording/files.hpp"

namespace seat_agent {
namespace {

using nlohmann::json;

// Bits per byte on an 8N1 line.
constexpr double kBitsPerByte = 10.0;
// A frame is late by this many periods before the data counts as stale.
constexpr double kMinStalePeriods = 2.0;
// A thesis line with the readings of a seated back (README "Performance": 473 bytes); the longest
// possible line is thesis::kMaxLineBytes (667).
constexpr double kThesisTypicalLineBytes = 473.0;

std::string number_text(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// Reads one JSON object's keys, each at most once, and rejects the keys it was never asked for.
class Section {
 public:
  Section(const std::string& origin, std::string prefix, const json& object)
      : origin_(origin), prefix_(std::move(prefix)), object_(object) {
    if (!object_.is_object()) {
      fail_at(prefix_.empty() ? std::string("(top level)") : prefix_.substr(0, prefix_.size() - 1),
              "expected an object, got " + object_.dump());
    }
  }

  [[noreturn]] void fail(const std::string& key, const std::string& what) const {
    fail_at(prefix_ + key, what);
  }
  [[noreturn]] void fail_at(const std::string& path, const std::string& what) const {
    throw ConfigError(origin_ + ": " + path + ": " + what);
  }

  const json* find(const std::string& key) {
    known_.push_back(key);
    const auto it = object_.find(key);
    return it == object_.end() ? nullptr : &*it;
  }

  // A number in [lo, hi] (bounds exclusive when asked); unit for the message ("V", "ms").
  template <typename T>
  void number(const std::string& key, T& out, double lo, double hi, const char* unit,
              bool lo_exclusive = false, bool hi_exclusive = false) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_number()) fail(key, "expected a number, got " + value->dump());
    const double v = value->get<double>();
    const std::string u = unit[0] == '\0' ? "" : std::string(" ") + unit;
    if (!std::isfinite(v)) fail(key, "expected a finite number");
    if (std::is_integral_v<T> && v != std::floor(v)) {
      fail(key, "expected a whole number, got " + value->dump());
    }
    if (lo_exclusive ? v <= lo : v < lo) {
      fail(key,
           value->dump() + (lo_exclusive ? " must be above " + number_text(lo) + u
                                         : " is below the " + number_text(lo) + u + " minimum"));
    }
    if (hi_exclusive ? v >= hi : v > hi) {
      fail(key,
           value->dump() + (hi_exclusive ? " must be below " + number_text(hi) + u
                                         : " is above the " + number_text(hi) + u + " maximum"));
    }
    out = static_cast<T>(v);
  }

  void boolean(const std::string& key, bool& out) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_boolean()) fail(key, "expected true or false, got " + value->dump());
    out = value->get<bool>();
  }

  void string(const std::string& key, std::string& out) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_string()) fail(key, "expected a string, got " + value->dump());
    out = value->get<std::string>();
  }

  // One of the given words, mapped by parse (nullopt: not one of them).
  template <typename T, typename Parse>
  void choice(const std::string& key, T& out, Parse parse, const char* choices) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_string()) fail(key, "expected one of " + std::string(choices));
    const std::optional<T> parsed = parse(value->get<std::string>());
    if (!parsed) fail(key, value->dump() + " is not one of " + choices);
    out = *parsed;
  }

  // A non-empty array of numbers, each in [lo, hi], strictly increasing.
  void increasing_numbers(const std::string& key, std::vector<double>& out, double lo, double hi,
                          const char* unit, std::size_t min_count = 1) {
    const json* value = find(key);
    if (value == nullptr) return;
    if (!value->is_array()) fail(key, "expected an array of numbers, got " + value->dump());
    std::vector<double> parsed;
    for (const json& v : *value) {
      if (!v.is_number() || !std::isfinite(v.get<double>())) {
        fail(key, "expected numbers, got " + v.dump());
      }
      const double x = v.get<double>();
      if (x < lo || x > hi) {
        fail(key,
             v.dump() + " is outside " + number_text(lo) + ".." + number_text(hi) + " " + unit);
      }
      if (!parsed.empty() && x <= parsed.back()) {
        fail(key, "must be strictly increasing (" + v.dump() + " after " +
                      number_text(parsed.back()) + ")");
      }
      parsed.push_back(x);
    }
    if (parsed.size() < min_count) {
      fail(key, "needs at least " + std::to_string(min_count) + " value(s), got " +
                    std::to_string(parsed.size()));
    }
    out = std::move(parsed);
  }

  // A nested object, if present.
  const json* object(const std::string& key) {
    const json* value = find(key);
    if (value != nullptr && !value->is_object()) {
      fail(key, "expected an object, got " + value->dump());
    }
    return value;
  }

  // Call once every key was read: anything else is a typo or a key from another version.
  void reject_unknown(const std::function<std::string(const std::string&)>& hint = {}) const {
    for (const auto& [key, value] : object_.items()) {
      if (std::find(known_.begin(), known_.end(), key) != known_.end()) continue;
      std::string what = "unknown key";
      if (hint) {
        if (std::string special = hint(key); !special.empty()) fail(key, what + ": " + special);
      }
      const std::string* best = nullptr;
      std::size_t best_distance = 3;  // suggest only close matches
      for (const auto& candidate : known_) {
        const std::size_t d = edit_distance(key, candidate);
        if (d < best_distance) {
          best_distance = d;
          best = &candidate;
        }
      }
      if (best != nullptr) what += " (did you mean " + prefix_ + *best + "?)";
      fail(key, what);
    }
  }

  const std::string& prefix() const { return prefix_; }

 private:
  const std::string& origin_;
  std::string prefix_;
  const json& object_;
  std::vector<std::string> known_;
};

std::optional<safety::LockoutReason> parse_reason(std::string_view text) {
  for (int i = 0; i <= static_cast<int>(safety::LockoutReason::kUnknown); ++i) {
    const auto reason = static_cast<safety::LockoutReason>(i);
    if (safety::to_string(reason) == text) return reason;
  }
  return std::nullopt;
}

std::optional<LockoutSource> parse_source(std::string_view text) {
  if (text == "local") return LockoutSource::kLocal;
  if (text == "hub") return LockoutSource::kHub;
  return std::nullopt;
}

std::optional<DdsProfile> parse_dds_profile(std::string_view text) {
  if (text == "loopback") return DdsProfile::kLoopback;
  if (text == "cabin") return DdsProfile::kCabin;
  return std::nullopt;
}

std::optional<InitialLockout> parse_initial(std::string_view text) {
  if (text == "unknown") return InitialLockout::kUnknown;
  if (text == "locked") return InitialLockout::kLocked;
  if (text == "unlocked") return InitialLockout::kUnlocked;
  return std::nullopt;
}

void read_controller(Section& s, AgentConfig& config) {
  ControllerConfig& c = config.controller;
  constexpr double kBig = 1e6;
  s.choice("mode", config.initial_mode, parse_control_mode, "off|auto|manual|thesis-p");
  s.number("manual_level", config.initial_manual_level, 0, 100, "");
  s.number("deadband_kpa", c.deadband_kpa, 0, 2, "kPa");
  s.number("vent_hysteresis_kpa", c.vent_hysteresis_kpa, 0, 2, "kPa");
  s.number("start_filter_s", c.start_filter_s, 0, 5, "s");
  s.number("kp_volts_per_kpa", c.kp_volts_per_kpa, 0, 100, "V/kPa");
  s.number("ki_volts_per_kpa_s", c.ki_volts_per_kpa_s, 0, 100, "V/(kPa s)");
  s.number("integrator_limit_volts", c.integrator_limit_volts, 0, 15, "V");
  s.number("min_run_volts", c.min_run_volts, 0, 15, "V");
  s.number("volts_slew_per_s", c.volts_slew_per_s, 0, 1000, "V/s", true);
  s.number("setpoint_rate_kpa_per_s", c.setpoint_rate_kpa_per_s, 0, 100, "kPa/s", true);
  s.number("max_setpoint_kpa", c.max_setpoint_kpa, 0, 6, "kPa", true);
  s.number("sweep_down_kpa", c.sweep_down_kpa, 0, 6, "kPa");
  s.number("passed_span_kpa", c.passed_span_kpa, 0, 6, "kPa", true);
  s.number("overshoot_margin", c.overshoot_margin, 0, kBig, "");
  s.number("box_weight", c.box_weight, 0, kBig, "");
  s.number("peak_weight", c.peak_weight, 0, kBig, "");
  s.number("peak_soft_kpa", c.peak_soft_kpa, 0, 1000, "kPa");
  s.number("peak_guard_kpa", c.peak_guard_kpa, 0, 40, "kPa");
  s.number("min_gain_cost", c.min_gain_cost, 0, 100, "");
  s.number("brd_tolerance", c.brd_tolerance, 0, 100, "BRD% points");
  s.number("robust_span_kpa", c.robust_span_kpa, 0, 2, "kPa");
  s.number("peak_limit_kpa", c.peak_limit_kpa, 0, 40, "kPa");
  s.number("peak_rise_kpa", c.peak_rise_kpa, 0, 5, "kPa");
  s.number("restart_brd_change", c.restart_brd_change, 0, kBig, "", true);
  s.number("restart_share_change", c.restart_share_change, 0, 1, "", true);
  s.number("restart_load_change", c.restart_load_change, 0, 1, "", true);
  s.number("restart_cop_change_m", c.restart_cop_change_m, 0, 1, "m", true);
  s.number("restart_after_ms", c.restart_after_ms, 0, 600000, "ms");
  s.number("manual_levels", c.manual_levels, 1, 100, "");
  s.number("thesis_kp_volts_per_kpa", c.thesis_kp_volts_per_kpa, 0, 100, "V/kPa");
  s.number("thesis_setpoint_gain_kpa", c.thesis_setpoint_gain_kpa, 0, 1000, "kPa");
  s.reject_unknown();
  if (config.initial_manual_level > c.manual_levels) {
    s.fail("manual_level", std::to_string(config.initial_manual_level) + " is above " + s.prefix() +
                               "manual_levels (" + std::to_string(c.manual_levels) + ")");
  }
  if (const auto problems = c.validate(); !problems.empty()) {
    s.fail_at("controller", problems.front());
  }
}

// A phase is held at most this long (an hour: a technician's bench run is minutes).
constexpr double kMaxPhaseMs = 3'600'000.0;
// The FSR 402's F_max (docs/sensing.md): no rig load above it.
constexpr double kMaxRigLoadN = 98.1;

void read_maintenance(const std::string& origin, Section& s, MaintenanceConfig& m) {
  s.string("rig_device", m.rig_device);
  s.number("rig_baud", m.rig_baud, 1200, 4'000'000, "baud");
  s.number("rig_timeout_ms", m.rig_timeout_ms, 100, 60000, "ms");
  s.string("calibration_out", m.calibration_out);
  if (const json* o = s.object("zero_check")) {
    Section z(origin, s.prefix() + "zero_check.", *o);
    z.number("settle_ms", m.zero_check.settle_ms, 0, kMaxPhaseMs, "ms");
    z.number("measure_ms", m.zero_check.measure_ms, 0, kMaxPhaseMs, "ms", true);
    z.number("threshold_us", m.zero_check.threshold_us, 0, 1000, "uS", true);
    z.reject_unknown();
  }
  if (const json* o = s.object("normalization")) {
    Section n(origin, s.prefix() + "normalization.", *o);
    n.number("settle_ms", m.normalization.settle_ms, 0, kMaxPhaseMs, "ms");
    n.number("measure_ms", m.normalization.measure_ms, 0, kMaxPhaseMs, "ms", true);
    n.increasing_numbers("load_points_n", m.normalization.load_points_n, 0.01, kMaxRigLoadN, "N");
    n.choice(
        "reference", m.normalization.reference,
        [](std::string_view t) -> std::optional<NormalizationOptions::Reference> {
          if (t == "known_load") return NormalizationOptions::Reference::kKnownLoad;
          if (t == "mat_mean") return NormalizationOptions::Reference::kMatMean;
          return std::nullopt;
        },
        "known_load|mat_mean");
    n.reject_unknown();
  }
  if (const json* o = s.object("preconditioning")) {
    Section p(origin, s.prefix() + "preconditioning.", *o);
    p.number("cycles", m.preconditioning.cycles, 4, 100, "");
    p.number("low_n", m.preconditioning.low_n, 0, kMaxRigLoadN, "N");
    p.number("high_n", m.preconditioning.high_n, 0, kMaxRigLoadN, "N", true);
    p.number("hold_ms", m.preconditioning.hold_ms, 0, kMaxPhaseMs, "ms", true);
    p.number("settle_ms", m.preconditioning.settle_ms, 0, kMaxPhaseMs, "ms");
    p.reject_unknown();
    if (!(m.preconditioning.low_n < m.preconditioning.high_n)) {
      p.fail("low_n", number_text(m.preconditioning.low_n) + " N must be below " + p.prefix() +
                          "high_n (" + number_text(m.preconditioning.high_n) + " N)");
    }
  }
  if (const json* o = s.object("recalibration")) {
    Section r(origin, s.prefix() + "recalibration.", *o);
    r.number("settle_ms", m.recalibration.settle_ms, 0, kMaxPhaseMs, "ms");
    r.number("measure_ms", m.recalibration.measure_ms, 0, kMaxPhaseMs, "ms", true);
    // The cubic fit needs at least 5 ramp points (RecalibrationProcedure).
    r.increasing_numbers("ramp_loads_n", m.recalibration.ramp_loads_n, 0.01, kMaxRigLoadN, "N", 5);
    r.increasing_numbers("assign_loads_n", m.recalibration.assign_loads_n, 0.01, kMaxRigLoadN, "N");
    r.reject_unknown();
  }
  s.reject_unknown();
}

void read_safety(Section& s, safety::SafetyConfig& c) {
  constexpr double kDay = 86'400'000.0;
  s.number("depressurization_kpa", c.depressurization_kpa, 15, 101.325, "kPa", true, true);
  s.number("repressurized_kpa", c.repressurized_kpa, 15, 101.325, "kPa");
  s.number("overvoltage_v", c.overvoltage_v, 0, 24, "V", true);
  s.number("overpressure_gauge_kpa", c.overpressure_gauge_kpa, 0, 6, "kPa", true);
  s.number("overpressure_clear_kpa", c.overpressure_clear_kpa, 0, 6, "kPa", true);
  s.number("board_silent_after_ms", c.board_silent_after_ms, 0, 60000, "ms", true);
  s.number("ttl_gauge_kpa", c.ttl_gauge_kpa, 0, 1, "kPa", false, true);
  s.number("fill_check_min_volts", c.fill_check_min_volts, 0, 15, "V");
  s.number("fill_check_window_ms", c.fill_check_window_ms, 0, kDay, "ms", true);
  s.number("fill_min_rise_kpa", c.fill_min_rise_kpa, 0, 6, "kPa");
  s.number("vent_check_window_ms", c.vent_check_window_ms, 0, kDay, "ms", true);
  s.number("vent_check_min_gauge_kpa", c.vent_check_min_gauge_kpa, 0, 6, "kPa");
  s.number("vent_min_fall_kpa", c.vent_min_fall_kpa, 0, 6, "kPa");
  s.number("leak_check_window_ms", c.leak_check_window_ms, 0, kDay, "ms", true);
  s.number("leak_max_fall_kpa", c.leak_max_fall_kpa, 0, 6, "kPa");
  s.number("leak_check_min_gauge_kpa", c.leak_check_min_gauge_kpa, 0, 6, "kPa");
  s.number("compressor_max_continuous_ms", c.compressor_max_continuous_ms, 0, kDay, "ms", true);
  s.number("compressor_window_ms", c.compressor_window_ms, 1000, 3'600'000, "ms");
  s.number("compressor_max_duty", c.compressor_max_duty, 0, 1, "", true);
  s.number("compressor_rest_ms", c.compressor_rest_ms, 0, kDay, "ms", true);
  s.reject_unknown([](const std::string& key) {
    if (key == "stale_after_ms") return std::string("set the top-level stale_after_ms");
    if (key == "lockout_unknown_after_ms") {
      return std::string("the agent decides when the lockout is known (lockout section)");
    }
    return std::string();
  });
}

}  // namespace

std::string_view to_string(InitialLockout initial) {
  switch (initial) {
    case InitialLockout::kUnknown:
      return "unknown";
    case InitialLockout::kLocked:
      return "locked";
    case InitialLockout::kUnlocked:
      return "unlocked";
  }
  return "unknown";
}

std::string_view to_string(LockoutSource source) {
  return source == LockoutSource::kHub ? "hub" : "local";
}

std::string_view to_string(DdsProfile profile) {
  return profile == DdsProfile::kCabin ? "cabin" : "loopback";
}

std::string_view to_string(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return "debug";
    case LogLevel::kInfo:
      return "info";
    case LogLevel::kWarn:
      return "warn";
    case LogLevel::kError:
      return "error";
  }
  return "info";
}

std::optional<LogLevel> parse_log_level(std::string_view text) {
  for (const LogLevel level :
       {LogLevel::kDebug, LogLevel::kInfo, LogLevel::kWarn, LogLevel::kError}) {
    if (to_string(level) == text) return level;
  }
  return std::nullopt;
}

bool is_valid_seat_id(std::string_view id) {
  if (id.size() < 2 || id.size() > 4) return false;
  for (std::size_t i = 0; i + 1 < id.size(); ++i) {
    if (id[i] < '0' || id[i] > '9') return false;
  }
  return id.back() >= 'A' && id.back() <= 'K';
}

std::uint32_t AgentConfig::effective_baud() const {
  return baud != 0 ? baud : firmware_bridge::default_baud(protocol);
}

double AgentConfig::frame_period_ms() const {
  const double line_bytes = protocol == firmware_bridge::Protocol::kThesis
                                ? kThesisTypicalLineBytes
                                : static_cast<double>(firmware_bridge::v1::kMaxWireBytes);
  const double line_ms = line_bytes * kBitsPerByte * 1000.0 / effective_baud();
  return std::max(1000.0 / rate_hz, line_ms);
}

namespace {
std::string replace_seat(std::string path, const std::string& seat) {
  const std::string token = "{seat}";
  for (std::size_t at = path.find(token); at != std::string::npos; at = path.find(token, at)) {
    path.replace(at, token.size(), seat);
    at += seat.size();
  }
  return path;
}
}  // namespace

std::string AgentConfig::status_file_path() const {
  return replace_seat(paths.status_file, seat_id);
}
std::string AgentConfig::control_socket_path() const {
  return replace_seat(paths.control_socket, seat_id);
}
std::string AgentConfig::outbox_path() const { return replace_seat(cabin.outbox, seat_id); }
std::string AgentConfig::calibration_out_path() const {
  return replace_seat(maintenance.calibration_out, seat_id);
}

void AgentConfig::validate(const std::string& where) const {
  const auto fail = [&](const std::string& key, const std::string& what) {
    throw ConfigError(where + ": " + key + ": " + what);
  };
  if (seat_id.empty()) fail("seat_id", "missing (give --seat-id, e.g. 12C)");
  if (!is_valid_seat_id(seat_id)) {
    fail("seat_id", "\"" + seat_id +
                        "\" is not a seat id (1 to 3 digits and a letter A-K in upper case, "
                        "e.g. 12C)");
  }
  if (device.empty()) fail("device", "missing (give --device PATH)");
  if (!(rate_hz >= kMinRateHz && rate_hz <= kMaxRateHz)) {
    fail("rate_hz", number_text(rate_hz) + " is outside 4..112 Hz");
  }
  const double period = frame_period_ms();
  char text[200];
  if (static_cast<double>(stale_after_ms) < kMinStalePeriods * period) {
    std::snprintf(text, sizeof text,
                  "%lld ms is shorter than two frame periods (%.0f ms at %g Hz, %u baud): every "
                  "late frame would stop the seat",
                  static_cast<long long>(stale_after_ms), kMinStalePeriods * period, rate_hz,
                  effective_baud());
    fail("stale_after_ms", text);
  }
  if (stale_after_ms > 2000) {
    fail("stale_after_ms", std::to_string(stale_after_ms) + " is above the 2000 ms maximum");
  }
  if (protocol == firmware_bridge::Protocol::kV1 &&
      static_cast<double>(watchdog_ms) < kMinStalePeriods * period) {
    std::snprintf(text, sizeof text,
                  "%u ms is shorter than two frame periods (%.0f ms): the board would trip its "
                  "watchdog between commands",
                  static_cast<unsigned>(watchdog_ms), kMinStalePeriods * period);
    fail("watchdog_ms", text);
  }
  safety::SafetyConfig s = safety;
  s.stale_after_ms = stale_after_ms;
  if (const auto problems = s.validate(); !problems.empty()) fail("safety", problems.front());
  if (paths.control_socket.empty()) fail("paths.control_socket", "must not be empty");
  if (!maintenance.rig_device.empty() && maintenance.rig_device == device) {
    fail("maintenance.rig_device",
         "\"" + device + "\" is the board's device; the rig has its own serial line");
  }
  if (lockout.source == LockoutSource::kHub) {
    if (lockout.initially != InitialLockout::kUnknown) {
      fail("lockout.initially",
           "must be \"unknown\" with lockout.source \"hub\": the seat is locked until the hub "
           "speaks");
    }
    if (cabin.domain_id < 0 || cabin.domain_id > 232) {
      fail("cabin.domain_id", std::to_string(cabin.domain_id) + " is outside 0..232");
    }
    if (cabin.outbox.empty()) fail("cabin.outbox", "must not be empty with lockout.source \"hub\"");
  }
  // sockaddr_un::sun_path holds 108 bytes including the terminating NUL.
  if (control_socket_path().size() > 107) {
    fail("paths.control_socket", "\"" + control_socket_path() + "\" is longer than 107 bytes");
  }
}

AgentConfig parse_agent_config(std::string_view json_text, const std::string& origin) {
  json document;
  try {
    document = json::parse(json_text);
  } catch (const json::parse_error& error) {
    std::string what = error.what();
    if (const auto at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
    throw ConfigError(origin + ": invalid JSON: " + what);
  }
  AgentConfig config;
  config.origin = origin;
  Section top(origin, "", document);
  top.string("seat_id", config.seat_id);
  top.string("device", config.device);
  top.choice("protocol", config.protocol, firmware_bridge::parse_protocol, "thesis|v1");
  top.number("baud", config.baud, 0, 4'000'000, "baud");
  top.number("rate_hz", config.rate_hz, kMinRateHz, kMaxRateHz, "Hz");
  top.number("watchdog_ms", config.watchdog_ms, firmware_bridge::v1::kMinWatchdogMs,
             firmware_bridge::v1::kMaxWatchdogMs, "ms");
  top.number("stale_after_ms", config.stale_after_ms, 1, 2000, "ms");
  top.string("mat", config.mat_file);
  top.string("calibration", config.calibration_file);
  if (const json* sensing = top.object("sensing")) {
    Section s(origin, "sensing.", *sensing);
    s.boolean("creep", config.sensing.creep.enabled);
    s.reject_unknown();
  }
  if (const json* controller = top.object("controller")) {
    Section s(origin, "controller.", *controller);
    read_controller(s, config);
  }
  if (const json* safety_section = top.object("safety")) {
    Section s(origin, "safety.", *safety_section);
    read_safety(s, config.safety);
  }
  if (const json* lockout = top.object("lockout")) {
    Section s(origin, "lockout.", *lockout);
    s.choice("source", config.lockout.source, parse_source, "local|hub");
    s.choice("initially", config.lockout.initially, parse_initial, "unknown|locked|unlocked");
    s.choice("reason", config.lockout.reason, parse_reason,
             "taxi|takeoff|landing|turbulence|emergency|crew|unknown");
    s.reject_unknown();
  }
  if (const json* cabin = top.object("cabin")) {
    Section s(origin, "cabin.", *cabin);
    s.number("domain_id", config.cabin.domain_id, 0, 232, "");
    s.choice("dds_profile", config.cabin.dds_profile, parse_dds_profile, "loopback|cabin");
    s.string("profiles_file", config.cabin.profiles_file);
    s.number("hub_silence_ms", config.cabin.hub_silence_ms, 200, 60000, "ms");
    s.string("outbox", config.cabin.outbox);
    s.reject_unknown();
  }
  if (const json* maintenance = top.object("maintenance")) {
    Section s(origin, "maintenance.", *maintenance);
    read_maintenance(origin, s, config.maintenance);
  }
  if (const json* paths = top.object("paths")) {
    Section s(origin, "paths.", *paths);
    s.string("status_file", config.paths.status_file);
    s.string("control_socket", config.paths.control_socket);
    s.number("status_period_ms", config.paths.status_period_ms, 50, 60000, "ms");
    s.reject_unknown();
  }
  if (const json* logging = top.object("logging")) {
    Section s(origin, "logging.", *logging);
    s.choice("level", config.logging.level, parse_log_level, "debug|info|warn|error");
    s.choice(
        "format", config.logging.format,
        [](std::string_view t) -> std::optional<LogFormat> {
          if (t == "json") return LogFormat::kJson;
          if (t == "text") return LogFormat::kText;
          return std::nullopt;
        },
        "json|text");
    s.reject_unknown();
  }
  top.reject_unknown();

  config.safety.stale_after_ms = config.stale_after_ms;
  if (const auto problems = config.safety.validate(); !problems.empty()) {
    throw ConfigError(origin + ": safety: " + problems.front());
  }
  if (!config.seat_id.empty() && !is_valid_seat_id(config.seat_id)) {
    throw ConfigError(origin + ": seat_id: \"" + config.seat_id +
                      "\" is not a seat id (1 to 3 digits and a letter A-K in upper case, "
                      "e.g. 12C)");
  }
  try {
    if (!config.mat_file.empty()) config.mat = mat::MatSpec::load(config.mat_file);
    // An absent file is a seat computer without a calibration of its own (a new or replaced
    // one): the factory default, until the hub's stored set arrives. A file that is there but
    // unreadable or invalid is an error: that is a broken seat, not a new one.
    std::error_code ec;
    config.calibration_file_absent = !config.calibration_file.empty() &&
                                     !std::filesystem::exists(config.calibration_file, ec) && !ec;
    if (!config.calibration_file.empty() && !config.calibration_file_absent) {
      config.calibration = load_calibration_file(config.calibration_file);
      config.calibration->validate(config.calibration_file, &config.mat);
    }
    config.sensing.validate(origin + ": sensing");
  } catch (const std::exception& error) {
    throw ConfigError(origin + ": " + error.what());
  }
  return config;
}

AgentConfig load_agent_config(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open configuration file");
  std::stringstream text;
  text << in.rdbuf();
  return parse_agent_config(text.str(), path);
}

std::string default_agent_config_json() {
  const AgentConfig d;
  const ControllerConfig& c = d.controller;
  const safety::SafetyConfig& s = d.safety;
  nlohmann::ordered_json j;
  j["seat_id"] = "12C";
  j["device"] = "/dev/ttyUSB0";
  j["protocol"] = "v1";
  j["baud"] = d.baud;
  j["rate_hz"] = d.rate_hz;
  j["watchdog_ms"] = d.watchdog_ms;
  j["stale_after_ms"] = d.stale_after_ms;
  j["mat"] = "";
  j["calibration"] = "";
  j["sensing"] = {{"creep", d.sensing.creep.enabled}};
  j["controller"] = {{"mode", to_string(d.initial_mode)},
                     {"manual_level", d.initial_manual_level},
                     {"deadband_kpa", c.deadband_kpa},
                     {"vent_hysteresis_kpa", c.vent_hysteresis_kpa},
                     {"start_filter_s", c.start_filter_s},
                     {"kp_volts_per_kpa", c.kp_volts_per_kpa},
                     {"ki_volts_per_kpa_s", c.ki_volts_per_kpa_s},
                     {"integrator_limit_volts", c.integrator_limit_volts},
                     {"min_run_volts", c.min_run_volts},
                     {"volts_slew_per_s", c.volts_slew_per_s},
                     {"setpoint_rate_kpa_per_s", c.setpoint_rate_kpa_per_s},
                     {"max_setpoint_kpa", c.max_setpoint_kpa},
                     {"sweep_down_kpa", c.sweep_down_kpa},
                     {"passed_span_kpa", c.passed_span_kpa},
                     {"overshoot_margin", c.overshoot_margin},
                     {"box_weight", c.box_weight},
                     {"peak_weight", c.peak_weight},
                     {"peak_soft_kpa", c.peak_soft_kpa},
                     {"peak_guard_kpa", c.peak_guard_kpa},
                     {"min_gain_cost", c.min_gain_cost},
                     {"brd_tolerance", c.brd_tolerance},
                     {"robust_span_kpa", c.robust_span_kpa},
                     {"peak_limit_kpa", c.peak_limit_kpa},
                     {"peak_rise_kpa", c.peak_rise_kpa},
                     {"restart_brd_change", c.restart_brd_change},
                     {"restart_share_change", c.restart_share_change},
                     {"restart_load_change", c.restart_load_change},
                     {"restart_cop_change_m", c.restart_cop_change_m},
                     {"restart_after_ms", c.restart_after_ms},
                     {"manual_levels", c.manual_levels},
                     {"thesis_kp_volts_per_kpa", c.thesis_kp_volts_per_kpa},
                     {"thesis_setpoint_gain_kpa", c.thesis_setpoint_gain_kpa}};
  j["safety"] = {{"depressurization_kpa", s.depressurization_kpa},
                 {"repressurized_kpa", s.repressurized_kpa},
                 {"overvoltage_v", s.overvoltage_v},
                 {"overpressure_gauge_kpa", s.overpressure_gauge_kpa},
                 {"overpressure_clear_kpa", s.overpressure_clear_kpa},
                 {"board_silent_after_ms", s.board_silent_after_ms},
                 {"ttl_gauge_kpa", s.ttl_gauge_kpa},
                 {"fill_check_min_volts", s.fill_check_min_volts},
                 {"fill_check_window_ms", s.fill_check_window_ms},
                 {"fill_min_rise_kpa", s.fill_min_rise_kpa},
                 {"vent_check_window_ms", s.vent_check_window_ms},
                 {"vent_check_min_gauge_kpa", s.vent_check_min_gauge_kpa},
                 {"vent_min_fall_kpa", s.vent_min_fall_kpa},
                 {"leak_check_window_ms", s.leak_check_window_ms},
                 {"leak_max_fall_kpa", s.leak_max_fall_kpa},
                 {"leak_check_min_gauge_kpa", s.leak_check_min_gauge_kpa},
                 {"compressor_max_continuous_ms", s.compressor_max_continuous_ms},
                 {"compressor_window_ms", s.compressor_window_ms},
                 {"compressor_max_duty", s.compressor_max_duty},
                 {"compressor_rest_ms", s.compressor_rest_ms}};
  j["lockout"] = {{"source", to_string(d.lockout.source)},
                  {"initially", to_string(d.lockout.initially)},
                  {"reason", safety::to_string(d.lockout.reason)}};
  j["paths"] = {{"status_file", d.paths.status_file},
                {"control_socket", d.paths.control_socket},
                {"status_period_ms", d.paths.status_period_ms}};
  j["cabin"] = {{"domain_id", d.cabin.domain_id},
                {"dds_profile", to_string(d.cabin.dds_profile)},
                {"profiles_file", d.cabin.profiles_file},
                {"hub_silence_ms", d.cabin.hub_silence_ms},
                {"outbox", d.cabin.outbox}};
  const MaintenanceConfig& m = d.maintenance;
  j["maintenance"] = {{"rig_device", m.rig_device},
                      {"rig_baud", m.rig_baud},
                      {"rig_timeout_ms", m.rig_timeout_ms},
                      {"calibration_out", m.calibration_out},
                      {"zero_check",
                       {{"settle_ms", m.zero_check.settle_ms},
                        {"measure_ms", m.zero_check.measure_ms},
                        {"threshold_us", m.zero_check.threshold_us}}},
                      {"normalization",
                       {{"settle_ms", m.normalization.settle_ms},
                        {"measure_ms", m.normalization.measure_ms},
                        {"load_points_n", m.normalization.load_points_n},
                        {"reference", "known_load"}}},
                      {"preconditioning",
                       {{"cycles", m.preconditioning.cycles},
                        {"low_n", m.preconditioning.low_n},
                        {"high_n", m.preconditioning.high_n},
                        {"hold_ms", m.preconditioning.hold_ms},
                        {"settle_ms", m.preconditioning.settle_ms}}},
                      {"recalibration",
                       {{"settle_ms", m.recalibration.settle_ms},
                        {"measure_ms", m.recalibration.measure_ms},
                        {"ramp_loads_n", m.recalibration.ramp_loads_n},
                        {"assign_loads_n", m.recalibration.assign_loads_n}}}};
  j["logging"] = {{"level", to_string(d.logging.level)}, {"format", "json"}};
  return j.dump(2) + "\n";
}

}  // namespace seat_agent
