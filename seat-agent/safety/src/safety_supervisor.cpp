#include "safety/safety_supervisor.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

namespace safety {
namespace {

std::string format(const char* fmt, double a, double b = 0) {
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, fmt, a, b);
  return buffer;
}

constexpr std::array<const char*, 22> kFaultNames = {"overvoltage",
                                                     "emergency_stop",
                                                     "depressurization",
                                                     "stale_mat",
                                                     "stale_pneumatics",
                                                     "board_not_answering",
                                                     "overpressure_1",
                                                     "overpressure_2",
                                                     "fill_no_rise_1",
                                                     "fill_no_rise_2",
                                                     "vent_no_fall_1",
                                                     "vent_no_fall_2",
                                                     "leak_1",
                                                     "leak_2",
                                                     "duty_limit",
                                                     "lockout_unknown",
                                                     "board_watchdog",
                                                     "request_invalid",
                                                     "cabin_sensor_range",
                                                     "cabin_sensor_stuck",
                                                     "mat_sensor",
                                                     "calibration"};

}  // namespace

std::string_view to_string(LockoutReason reason) {
  switch (reason) {
    case LockoutReason::kNone:
      return "none";
    case LockoutReason::kTaxi:
      return "taxi";
    case LockoutReason::kTakeoff:
      return "takeoff";
    case LockoutReason::kLanding:
      return "landing";
    case LockoutReason::kTurbulence:
      return "turbulence";
    case LockoutReason::kEmergency:
      return "emergency";
    case LockoutReason::kCrew:
      return "crew";
    case LockoutReason::kUnknown:
      return "unknown";
  }
  return "unknown";
}

std::string_view to_string(SafetyState state) {
  switch (state) {
    case SafetyState::kNormal:
      return "normal";
    case SafetyState::kLockout:
      return "lockout";
    case SafetyState::kStaleData:
      return "stale_data";
    case SafetyState::kFaultSafe:
      return "fault_safe";
    case SafetyState::kDepressurized:
      return "depressurized";
    case SafetyState::kEmergencyStop:
      return "emergency_stop";
    case SafetyState::kOvervoltage:
      return "overvoltage";
  }
  return "unknown";
}

std::string fault_names(std::uint32_t faults) {
  std::string out;
  for (std::size_t bit = 0; bit < kFaultNames.size(); ++bit) {
    if ((faults & (1u << bit)) == 0) continue;
    if (!out.empty()) out += ',';
    out += kFaultNames[bit];
  }
  return out;
}

std::vector<std::string> SafetyConfig::validate() const {
  std::vector<std::string> problems;
  const auto need = [&](bool ok, const char* what) {
    if (!ok) problems.emplace_back(what);
  };
  need(depressurization_kpa > 15 && depressurization_kpa < 101.325,
       "depressurization_kpa must be between 15 and 101.325");
  need(repressurized_kpa >= depressurization_kpa,
       "repressurized_kpa must not be below depressurization_kpa");
  need(cabin_sensor_min_kpa >= 0 && cabin_sensor_min_kpa < depressurization_kpa &&
           cabin_sensor_max_kpa > repressurized_kpa,
       "the cabin sensor's range must hold depressurization_kpa and repressurized_kpa");
  need(cabin_stuck_after_ms > 0, "cabin_stuck_after_ms must be > 0");
  need(cabin_stuck_band_kpa >= 0 && cabin_stuck_band_kpa < 1.0,
       "cabin_stuck_band_kpa must be in [0, 1) kPa");
  need(overvoltage_v > 0 && overvoltage_v <= 24.0, "overvoltage_v must be in (0, 24] V");
  need(overpressure_gauge_kpa > 0 && overpressure_gauge_kpa <= 6.0,
       "overpressure_gauge_kpa must be in (0, 6] kPa (the air-springs' limit)");
  need(overpressure_clear_kpa < overpressure_gauge_kpa && overpressure_clear_kpa > 0,
       "overpressure_clear_kpa must be below overpressure_gauge_kpa");
  need(stale_after_ms > 0 && stale_after_ms <= 2000, "stale_after_ms must be in (0, 2000] ms");
  need(board_silent_after_ms > 0, "board_silent_after_ms must be > 0");
  need(ttl_gauge_kpa >= 0 && ttl_gauge_kpa < 1.0, "ttl_gauge_kpa must be in [0, 1) kPa");
  need(fill_check_window_ms > 0 && vent_check_window_ms > 0 && leak_check_window_ms > 0,
       "fault check windows must be > 0 ms");
  need(compressor_max_continuous_ms > 0 && compressor_rest_ms > 0,
       "compressor limits must be > 0 ms");
  need(compressor_window_ms >= 1000 && compressor_window_ms <= 3'600'000,
       "compressor_window_ms must be 1 s to 1 h");
  need(compressor_max_duty > 0 && compressor_max_duty <= 1,
       "compressor_max_duty must be in (0, 1]");
  return problems;
}

SafetySupervisor::SafetySupervisor(SafetyConfig config) : config_(config) {
  if (const auto problems = config_.validate(); !problems.empty()) {
    std::string text = "invalid safety configuration:";
    for (const auto& p : problems) text += " " + p + ";";
    throw std::invalid_argument(text);
  }
  duty_ms_per_s_.assign(static_cast<std::size_t>(config_.compressor_window_ms / 1000), 0);
  decision_.events.reserve(8);
}

void SafetySupervisor::note(const std::string& cause) {
  if (!pending_cause_.empty()) pending_cause_ += "; ";
  pending_cause_ += cause;
}

void SafetySupervisor::handle_reset(const SafetyInputs& in) {
  if (!in.reset_requested || (faults_ & kLatchedFaults) == 0) return;
  const bool pneumatics_fresh =
      in.pneumatic_ms && in.now_ms - *in.pneumatic_ms <= config_.stale_after_ms;
  if ((faults_ & kFaultOvervoltage) != 0) {
    if (in.supply_volts && *in.supply_volts <= config_.overvoltage_v) {
      clear(kFaultOvervoltage, [&] {
        return std::string(format("reset: supply %.1f V is back at or below %.1f V",
                                  *in.supply_volts, config_.overvoltage_v));
      });
    } else {
      note("reset refused: supply still above the limit or unknown");
    }
  }
  if ((faults_ & kFaultEmergencyStop) != 0) {
    if (!in.emergency_stop) {
      clear(kFaultEmergencyStop, [&] { return std::string("reset: emergency stop released"); });
    } else {
      note("reset refused: emergency stop still pressed");
    }
  }
  // The sensor first: a depressurization is only unmasked by a reading the seat trusts.
  if ((faults_ & kFaultCabinSensorRange) != 0) {
    if (pneumatics_fresh && cabin_in_range(in.cabin_pressure_kpa)) {
      clear(kFaultCabinSensorRange, [&] {
        return std::string(
            format("reset: cabin sensor reads %.2f kPa, in range", in.cabin_pressure_kpa));
      });
    } else {
      note(format("reset refused: cabin sensor %.2f kPa still outside its range (or stale)",
                  in.cabin_pressure_kpa));
    }
  }
  if ((faults_ & kFaultCabinSensorStuck) != 0) {
    if (pneumatics_fresh &&
        std::abs(in.cabin_pressure_kpa - cabin_run_kpa_) > config_.cabin_stuck_band_kpa) {
      clear(kFaultCabinSensorStuck, [&] {
        return std::string(format("reset: cabin sensor moved from %.3f to %.3f kPa", cabin_run_kpa_,
                                  in.cabin_pressure_kpa));
      });
      cabin_run_since_ms_ = -1;
    } else {
      note(
          format("reset refused: cabin sensor still stuck at %.3f kPa (or stale)", cabin_run_kpa_));
    }
  }
  // This very reading is judged by check_cabin_sensor after the reset: its range counts here too.
  const bool cabin_trusted = pneumatics_fresh && cabin_in_range(in.cabin_pressure_kpa) &&
                             (faults_ & (kFaultCabinSensorRange | kFaultCabinSensorStuck)) == 0;
  if ((faults_ & kFaultDepressurization) != 0) {
    if (in.hub_depressurized) {
      note("reset refused: the hub still reports the cabin depressurized");
    } else if (cabin_trusted && in.cabin_pressure_kpa >= config_.repressurized_kpa) {
      clear(kFaultDepressurization, [&] {
        return std::string(format("reset: cabin %.1f kPa is at or above %.1f kPa",
                                  in.cabin_pressure_kpa, config_.repressurized_kpa));
      });
    } else {
      note(format("reset refused: cabin %.1f kPa is no trusted reading at or above %.1f kPa",
                  in.cabin_pressure_kpa, config_.repressurized_kpa));
    }
  }
  constexpr std::uint32_t kActuatorFaults = kFaultFillNoRise1 | kFaultFillNoRise2 |
                                            kFaultVentNoFall1 | kFaultVentNoFall2 | kFaultLeak1 |
                                            kFaultLeak2;
  if ((faults_ & kActuatorFaults) != 0) {
    const std::uint32_t cleared = faults_ & kActuatorFaults;  // named before they are cleared
    clear(cleared, [&] {
      return "reset: actuator faults cleared (" + fault_names(cleared) +
             "); detection starts again";
    });
    watch_ = {};
    mode_ = {Mode::kIdle, Mode::kIdle};
  }
}

void SafetySupervisor::check_supply_and_cabin(const SafetyInputs& in) {
  if (in.emergency_stop)
    raise(kFaultEmergencyStop, [&] { return std::string("emergency stop pressed"); });
  if (in.supply_volts && !(*in.supply_volts <= config_.overvoltage_v)) {  // NaN trips too
    raise(kFaultOvervoltage, [&] {
      return std::string(
          format("supply %.2f V above %.1f V", *in.supply_volts, config_.overvoltage_v));
    });
  }
  // Only a reading that is fresh, in range and alive may latch; the hub's word latches always.
  constexpr std::uint32_t kUntrusted =
      kFaultStalePneumatics | kFaultCabinSensorRange | kFaultCabinSensorStuck;
  if ((faults_ & kUntrusted) == 0 && in.cabin_pressure_kpa < config_.depressurization_kpa) {
    raise(kFaultDepressurization, [&] {
      return std::string(format("cabin pressure %.2f kPa below %.1f kPa", in.cabin_pressure_kpa,
                                config_.depressurization_kpa));
    });
  }
  if (in.hub_depressurized) {
    raise(kFaultDepressurization,
          [&] { return std::string("the hub reports the cabin depressurized"); });
  }
}

bool SafetySupervisor::cabin_in_range(double kpa) const {
  return kpa >= config_.cabin_sensor_min_kpa && kpa <= config_.cabin_sensor_max_kpa;
}

// Judged only on fresh readings: a stale one is the freshness check's, and a run of identical
// readings broken by a gap restarts (the board may have restarted its sampling).
void SafetySupervisor::check_cabin_sensor(const SafetyInputs& in) {
  if ((faults_ & kFaultStalePneumatics) != 0) {
    cabin_run_since_ms_ = -1;
    return;
  }
  const double kpa = in.cabin_pressure_kpa;
  if (!cabin_in_range(kpa)) {
    raise(kFaultCabinSensorRange, [&] {
      return std::string(
          format("cabin sensor reads %.2f kPa, outside %.0f..", kpa, config_.cabin_sensor_min_kpa) +
          format("%.0f kPa: not used", config_.cabin_sensor_max_kpa));
    });
  }
  if (cabin_run_since_ms_ < 0 || std::abs(kpa - cabin_run_kpa_) > config_.cabin_stuck_band_kpa) {
    cabin_run_kpa_ = kpa;
    cabin_run_since_ms_ = in.now_ms;
  } else if (in.now_ms - cabin_run_since_ms_ >= config_.cabin_stuck_after_ms) {
    raise(kFaultCabinSensorStuck, [&] {
      return std::string(format("cabin sensor stuck at %.3f kPa for %.0f s: not used",
                                cabin_run_kpa_,
                                static_cast<double>(in.now_ms - cabin_run_since_ms_) / 1000.0));
    });
  }
}

void SafetySupervisor::check_sensing(const SafetyInputs& in) {
  if (in.mat_sensor_fault) {
    raise(kFaultMatSensor, [&] { return std::string("mat cells shorted or saturated"); });
  } else {
    clear(kFaultMatSensor, [&] { return std::string("mat cells read again"); });
  }
  if (in.calibration_fault) {
    raise(kFaultCalibration, [&] { return std::string("calibration missing or failed"); });
  } else {
    clear(kFaultCalibration, [&] { return std::string("calibration in order"); });
  }
}

void SafetySupervisor::check_freshness(const SafetyInputs& in) {
  const auto fresh = [&](const std::optional<std::int64_t>& t) {
    return t && in.now_ms - *t <= config_.stale_after_ms;
  };
  if (!fresh(in.mat_frame_ms)) {
    raise(kFaultStaleMat, [&] {
      return std::string(in.mat_frame_ms ? format("no mat frame for %.0f ms",
                                                  static_cast<double>(in.now_ms - *in.mat_frame_ms))
                                         : std::string("no mat frame yet"));
    });
  } else {
    clear(kFaultStaleMat, [&] { return std::string("mat frames fresh again"); });
  }
  const bool values_ok = std::isfinite(in.cabin_pressure_kpa) &&
                         std::isfinite(in.air_spring_gauge_kpa[0]) &&
                         std::isfinite(in.air_spring_gauge_kpa[1]);
  if (!fresh(in.pneumatic_ms) || !values_ok) {
    raise(kFaultStalePneumatics, [&] {
      return std::string(!values_ok ? std::string("pneumatic reading is not a number")
                         : in.pneumatic_ms
                             ? format("no pneumatic reading for %.0f ms",
                                      static_cast<double>(in.now_ms - *in.pneumatic_ms))
                             : std::string("no pneumatic reading yet"));
    });
  } else {
    clear(kFaultStalePneumatics, [&] { return std::string("pneumatic readings fresh again"); });
  }
  // A v1 board echoes the command it applied; if it stops doing so, it is not listening.
  if (in.board_applied_command_seq && in.last_sent_command_seq &&
      *in.board_applied_command_seq != *in.last_sent_command_seq) {
    if (board_seq_mismatch_since_ms_ < 0) board_seq_mismatch_since_ms_ = in.now_ms;
    if (in.now_ms - board_seq_mismatch_since_ms_ > config_.board_silent_after_ms) {
      raise(kFaultBoardNotAnswering, [&] {
        return std::string(format("board has not applied our commands for %.0f ms (it echoes %.0f)",
                                  static_cast<double>(in.now_ms - board_seq_mismatch_since_ms_),
                                  *in.board_applied_command_seq));
      });
    }
  } else {
    board_seq_mismatch_since_ms_ = -1;
    clear(kFaultBoardNotAnswering, [&] { return std::string("board applies our commands again"); });
  }
  if (in.board_watchdog_tripped) {
    raise(kFaultBoardWatchdog, [&] { return std::string("board reports its watchdog tripped"); });
  } else {
    clear(kFaultBoardWatchdog, [&] { return std::string("board watchdog clear"); });
  }
  if (!in.lockout.known) {
    raise(kFaultLockoutUnknown,
          [&] { return std::string("lockout state unknown (no word from the hub): held locked"); });
  } else {
    clear(kFaultLockoutUnknown, [&] { return std::string("lockout state known"); });
  }
}

void SafetySupervisor::check_springs(const SafetyInputs& in) {
  if ((faults_ & kFaultStalePneumatics) != 0) {
    watch_ = {};
    filter_started_ = false;
    return;
  }
  const std::array<std::uint32_t, 2> over{kFaultOverpressure1, kFaultOverpressure2};
  const std::array<std::uint32_t, 2> no_rise{kFaultFillNoRise1, kFaultFillNoRise2};
  const std::array<std::uint32_t, 2> no_fall{kFaultVentNoFall1, kFaultVentNoFall2};
  const std::array<std::uint32_t, 2> leak{kFaultLeak1, kFaultLeak2};
  constexpr double kFilterTimeConstantMs = 500.0;
  const double dt_ms = static_cast<double>(std::max<std::int64_t>(0, in.now_ms - previous_ms_));
  const double alpha = filter_started_ ? dt_ms / (kFilterTimeConstantMs + dt_ms) : 1.0;
  filter_started_ = true;
  for (std::size_t i = 0; i < 2; ++i) {
    filtered_kpa_[i] += alpha * (in.air_spring_gauge_kpa[i] - filtered_kpa_[i]);
  }
  for (std::size_t i = 0; i < 2; ++i) {
    const double raw = in.air_spring_gauge_kpa[i];
    const double p = filtered_kpa_[i];
    const double n = static_cast<double>(i + 1);
    if (raw > config_.overpressure_gauge_kpa) {
      raise(over[i], [&] {
        return std::string(format("air-spring %.0f at %.2f kPa gauge: venting it", n, raw));
      });
    } else if (raw < config_.overpressure_clear_kpa) {
      clear(over[i], [&] {
        return std::string(
            format("air-spring %.0f back below %.1f kPa", n, config_.overpressure_clear_kpa));
      });
    }

    // What the board has been doing to this spring since the last update.
    const ActuatorCommand& c = in.applied_command ? *in.applied_command : previous_command_;
    Mode mode = Mode::kHolding;
    if ((c.valves & kVent[i]) != 0) {
      mode = Mode::kVenting;
    } else if ((c.valves & kFill[i]) != 0 && (c.valves & kInlet) != 0 &&
               c.compressor_volts >= config_.fill_check_min_volts) {
      mode = Mode::kFilling;
    } else if ((c.valves & kFill[i]) != 0) {
      mode = Mode::kIdle;  // open to the manifold without a strong pump: nothing to judge
    }
    SpringWatch& w = watch_[i];
    if (mode != mode_[i] || w.since_ms < 0) {
      mode_[i] = mode;
      w = {in.now_ms, p};
      continue;
    }
    const std::int64_t elapsed = in.now_ms - w.since_ms;
    switch (mode) {
      case Mode::kFilling:
        if (elapsed >= config_.fill_check_window_ms) {
          if (p - w.start_kpa < config_.fill_min_rise_kpa) {
            raise(no_rise[i], [&] {
              return std::string(
                  format("compressor filling air-spring %.0f but it rose only %.2f kPa", n,
                         p - w.start_kpa));
            });
          }
          w = {in.now_ms, p};
        }
        break;
      case Mode::kVenting:
        if (w.start_kpa < config_.vent_check_min_gauge_kpa) {
          w = {in.now_ms, p};
        } else if (elapsed >= config_.vent_check_window_ms) {
          if (w.start_kpa - p < config_.vent_min_fall_kpa) {
            raise(no_fall[i], [&] {
              return std::string(
                  format("air-spring %.0f vented but fell only %.2f kPa: stuck "
                         "sensor or valve",
                         n, w.start_kpa - p));
            });
          }
          w = {in.now_ms, p};
        }
        break;
      case Mode::kHolding:
        if (w.start_kpa < config_.leak_check_min_gauge_kpa) {
          w = {in.now_ms, p};
        } else if (elapsed >= config_.leak_check_window_ms) {
          if (w.start_kpa - p > config_.leak_max_fall_kpa) {
            raise(leak[i], [&] {
              return std::string(
                  format("air-spring %.0f lost %.2f kPa with its valves closed: leak", n,
                         w.start_kpa - p));
            });
          }
          w = {in.now_ms, p};
        }
        break;
      case Mode::kIdle:
        w = {in.now_ms, p};
        break;
    }
  }
}

std::int64_t SafetySupervisor::compressor_on_ms_in_window() const { return duty_total_ms_; }

void SafetySupervisor::check_duty(const SafetyInputs& in) {
  const std::int64_t dt_ms = std::max<std::int64_t>(0, in.now_ms - previous_ms_);
  const bool was_on =
      (in.applied_command ? *in.applied_command : previous_command_).compressor_volts > 0;
  // Advance the ring to this second, forgetting what fell out of the window.
  const auto buckets = static_cast<std::int64_t>(duty_ms_per_s_.size());
  const std::int64_t now_s = in.now_ms / 1000;
  for (std::int64_t s = duty_head_s_ + 1; s <= now_s && s <= duty_head_s_ + buckets; ++s) {
    auto& bucket = duty_ms_per_s_[static_cast<std::size_t>(s % buckets)];
    duty_total_ms_ -= bucket;
    bucket = 0;
  }
  if (now_s > duty_head_s_ + buckets) {
    std::fill(duty_ms_per_s_.begin(), duty_ms_per_s_.end(), 0);
    duty_total_ms_ = 0;
  }
  duty_head_s_ = std::max(duty_head_s_, now_s);
  if (was_on) {
    auto& bucket = duty_ms_per_s_[static_cast<std::size_t>(now_s % buckets)];
    const auto add = static_cast<std::uint16_t>(std::min<std::int64_t>(dt_ms, 60000));
    bucket = static_cast<std::uint16_t>(std::min<int>(bucket + add, 60000));
    duty_total_ms_ += add;
    if (compressor_on_since_ms_ < 0) compressor_on_since_ms_ = previous_ms_;
  } else {
    compressor_on_since_ms_ = -1;
  }
  const double duty =
      static_cast<double>(duty_total_ms_) / static_cast<double>(config_.compressor_window_ms);
  const std::int64_t continuous =
      compressor_on_since_ms_ < 0 ? 0 : in.now_ms - compressor_on_since_ms_;
  if (continuous > config_.compressor_max_continuous_ms || duty > config_.compressor_max_duty) {
    compressor_rest_until_ms_ = in.now_ms + config_.compressor_rest_ms;
    raise(kFaultDutyLimit, [&] {
      return std::string(continuous > config_.compressor_max_continuous_ms
                             ? format("compressor ran %.0f s without a break: resting %.0f s",
                                      static_cast<double>(continuous) / 1000.0,
                                      static_cast<double>(config_.compressor_rest_ms) / 1000.0)
                             : format("compressor duty %.0f %% over the window: resting %.0f s",
                                      duty * 100.0,
                                      static_cast<double>(config_.compressor_rest_ms) / 1000.0));
    });
  } else if (in.now_ms >= compressor_rest_until_ms_) {
    clear(kFaultDutyLimit, [&] { return std::string("compressor rested"); });
  }
}

SafetyState SafetySupervisor::choose_state(const SafetyInputs& in) const {
  if ((faults_ & kFaultOvervoltage) != 0) return SafetyState::kOvervoltage;
  if ((faults_ & kFaultEmergencyStop) != 0) return SafetyState::kEmergencyStop;
  if ((faults_ & kFaultDepressurization) != 0) return SafetyState::kDepressurized;
  if ((faults_ & (kFaultStaleMat | kFaultStalePneumatics | kFaultBoardNotAnswering)) != 0) {
    return SafetyState::kStaleData;
  }
  // A bad cabin sensor also spoils both gauge pressures (channel - cabin): vent, like an
  // actuator fault.
  if ((faults_ & (kFaultFillNoRise1 | kFaultFillNoRise2 | kFaultVentNoFall1 | kFaultVentNoFall2 |
                  kFaultLeak1 | kFaultLeak2 | kFaultCabinSensorRange | kFaultCabinSensorStuck)) !=
      0) {
    return SafetyState::kFaultSafe;
  }
  if (!in.lockout.known || in.lockout.active) return SafetyState::kLockout;
  return SafetyState::kNormal;
}

ActuatorCommand SafetySupervisor::sanitise(const ActuatorCommand& request) {
  ActuatorCommand c{static_cast<std::uint8_t>(request.valves & 0x1F), request.compressor_volts};
  bool invalid = request.valves != c.valves;
  if (c.compressor_volts > kMaxVolts) {
    c.compressor_volts = kMaxVolts;
    invalid = true;
  }
  for (std::size_t i = 0; i < 2; ++i) {
    if ((c.valves & kFill[i]) != 0 && (c.valves & kVent[i]) != 0) {
      c.valves = static_cast<std::uint8_t>(c.valves & ~kFill[i]);  // would dump the pump's air
      invalid = true;
    }
  }
  if (invalid) {
    raise(kFaultRequestInvalid,
          [&] { return std::string("controller request out of bounds: corrected"); });
  } else {
    clear(kFaultRequestInvalid, [&] { return std::string("controller request valid"); });
  }
  return c;
}

const SafetyDecision& SafetySupervisor::update(const SafetyInputs& in,
                                               const ActuatorCommand& request) {
  if (!started_) {
    started_ = true;
    previous_ms_ = in.now_ms;
    duty_head_s_ = in.now_ms / 1000;
  }
  decision_.events.clear();
  faults_before_ = faults_;
  pending_cause_.clear();
  const SafetyState state_before = state_;

  handle_reset(in);
  check_freshness(in);
  check_cabin_sensor(in);
  check_supply_and_cabin(in);
  check_sensing(in);
  check_springs(in);
  check_duty(in);
  const ActuatorCommand requested = sanitise(request);
  state_ = choose_state(in);
  const bool pneumatics_fresh = (faults_ & kFaultStalePneumatics) == 0;

  ActuatorCommand out;
  switch (state_) {
    case SafetyState::kOvervoltage:
    case SafetyState::kStaleData:
      break;  // everything off; valves are normally closed
    case SafetyState::kEmergencyStop:
    case SafetyState::kDepressurized:
    case SafetyState::kFaultSafe:
      out.valves = kVentBoth;
      break;
    case SafetyState::kLockout:
      for (std::size_t i = 0; i < 2; ++i) {
        if (!pneumatics_fresh || in.air_spring_gauge_kpa[i] > config_.ttl_gauge_kpa) {
          out.valves |= kVent[i];
        }
      }
      break;
    case SafetyState::kNormal:
      out = requested;
      break;
  }
  // An over-pressurised air-spring is vented in every state that powers valves.
  if (state_ != SafetyState::kOvervoltage && pneumatics_fresh) {
    const std::array<std::uint32_t, 2> over{kFaultOverpressure1, kFaultOverpressure2};
    for (std::size_t i = 0; i < 2; ++i) {
      if ((faults_ & over[i]) != 0) {
        out.valves = static_cast<std::uint8_t>((out.valves & ~kFill[i]) | kVent[i]);
      }
    }
  }
  const bool fill_path = (out.valves & kInlet) != 0 && (out.valves & (kFill[0] | kFill[1])) != 0;
  if (!fill_path || (faults_ & kFaultDutyLimit) != 0) out.compressor_volts = 0;

  decision_.command = out;
  decision_.state = state_;
  decision_.faults = faults_;
  decision_.adjustments_allowed = state_ == SafetyState::kNormal;
  decision_.acked_lockout_seq =
      in.lockout.known ? std::optional<std::uint32_t>(in.lockout.seq) : std::nullopt;
  decision_.lockout_compliant = in.lockout.known && in.lockout.active && pneumatics_fresh &&
                                out.compressor_volts == 0 &&
                                in.air_spring_gauge_kpa[0] <= config_.ttl_gauge_kpa &&
                                in.air_spring_gauge_kpa[1] <= config_.ttl_gauge_kpa;

  if (state_ != state_before && pending_cause_.empty()) {
    // No fault changed: the lockout did.
    pending_cause_ = !in.lockout.known ? std::string("lockout state unknown")
                     : in.lockout.active
                         ? "lockout " + std::string(to_string(in.lockout.reason)) + " (seq " +
                               std::to_string(in.lockout.seq) + ")"
                         : "lockout released (seq " + std::to_string(in.lockout.seq) + ")";
  }
  // A refused reset changes nothing but is still worth a line in the log.
  if (state_ != state_before || faults_ != faults_before_ || !pending_cause_.empty()) {
    decision_.events.push_back({in.now_ms, state_before, state_, faults_ & ~faults_before_,
                                faults_before_ & ~faults_, pending_cause_});
  }
  previous_command_ = out;
  previous_ms_ = in.now_ms;
  return decision_;
}

}  // namespace safety
