// The seat's safety supervisor: it sits between the lumbar controller and the board and has the
// last word over every actuator command. Pure: fed by values and a clock in milliseconds; the
// seat agent calls update() once per control period and sends what it returns.
//
//   safety::SafetySupervisor supervisor(safety::SafetyConfig{});
//   safety::SafetyInputs in;            // fill from the latest frame, the hub and the panel
//   in.now_ms = now; in.cabin_pressure_kpa = 101.3; ...
//   const safety::SafetyDecision& d = supervisor.update(in, controller_request);
//   board.send(d.command);              // never the request itself
//   for (const auto& e : d.events) log(e);  // every transition, with its cause
//
// Rules, from the highest priority down (thesis §6.3.1, and the seat's own
// safety requirements in docs/seat-agent.md):
//   supply above 23 V ............ everything off, latched until reset
//   emergency stop ................ compressor off, vent, latched until reset
//   cabin below 55.2 kPa .......... compressor off, vent, latched until reset; from a plausible
//                                   reading of the seat's own sensor or the hub's word
//   cabin sensor out of range ..... (15..130 kPa) or stuck: the reading neither latches nor
//                                   resets a depressurization; vent (safe mode), latched
//   stale data / board silent ..... compressor off, valves closed, until data is fresh again
//   sensor or actuator fault ...... compressor off, vent (safe mode), latched until reset
//   lockout active or unknown ..... controller ignored; vent to the take-off/landing state, then
//                                   hold closed; compliant once there
//   an air-spring above 6 kPa ..... vent that air-spring (in every state that can power valves)
//   compressor duty limit ......... compressor off until it has cooled down
//   mat sensor, calibration ....... reported only: sensing copes (excludes cells, factory curves)
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace safety {

// What goes to the board: the five valves (firmware_bridge::ValveBit mask) and compressor volts.
struct ActuatorCommand {
  std::uint8_t valves = 0;
  std::uint8_t compressor_volts = 0;
  bool operator==(const ActuatorCommand&) const = default;
};

// Valve bits, as firmware_bridge::ValveBit (kept here so the library stands on its own).
inline constexpr std::uint8_t kInlet = 1u << 0;
inline constexpr std::uint8_t kFill[2] = {1u << 1, 1u << 2};
inline constexpr std::uint8_t kVent[2] = {1u << 3, 1u << 4};
inline constexpr std::uint8_t kVentBoth = (1u << 3) | (1u << 4);
inline constexpr std::uint8_t kMaxVolts = 15;

enum class LockoutReason : std::uint8_t {
  kNone,
  kTaxi,
  kTakeoff,
  kLanding,
  kTurbulence,
  kEmergency,
  kCrew,
  kUnknown
};
std::string_view to_string(LockoutReason reason);

// The lockout as the seat knows it (from the hub, or set locally); the hub's own order, with its
// history, is cabin_hub::LockoutState.
struct KnownLockout {
  bool known = false;  // false at start-up or when the hub has gone silent: treated as locked
  bool active = false;
  LockoutReason reason = LockoutReason::kNone;
  std::uint32_t seq = 0;  // the hub's lockout sequence number
};

struct SafetyInputs {
  std::int64_t now_ms = 0;
  // Time of the newest good mat frame and of the newest pneumatic reading (the same frame on both
  // protocols today; kept apart so a board that stops sampling one is caught).
  std::optional<std::int64_t> mat_frame_ms;
  std::optional<std::int64_t> pneumatic_ms;
  double cabin_pressure_kpa = 101.325;  // absolute, the seat's own MPXHZ6130A
  // The hub's CabinState.depressurized: the cabin's verdict from every seat's sensor. Latches a
  // depressurization even when this seat's own reading is stale or implausible.
  bool hub_depressurized = false;
  // Reported by sensing, judged elsewhere: mat cells shorted or saturated for a while, and a
  // calibration that is missing (the factory default where a file was expected) or failed.
  bool mat_sensor_fault = false;
  bool calibration_fault = false;
  std::array<double, 2> air_spring_gauge_kpa{};  // 0 = lower (1), 1 = upper (2)
  std::optional<double> supply_volts;            // thesis boards have no supply monitor
  // v1 boards echo the last command they applied; nullopt for the thesis protocol.
  std::optional<std::uint16_t> board_applied_command_seq;
  std::optional<std::uint16_t> last_sent_command_seq;
  bool board_watchdog_tripped = false;
  KnownLockout lockout;
  bool emergency_stop = false;   // the crew's button or a hub command; latches
  bool reset_requested = false;  // clears latched faults whose cause has gone
  // What the board really does since the last update, when the link cannot say what the
  // decision said: the thesis link moves both air-springs together (vent before inflate), so a
  // decision to fill one spring and vent the other vents both. The actuator checks (fill, vent,
  // leak) and the duty limit judge this; nullopt: the last decision (v1, per-valve commands).
  std::optional<ActuatorCommand> applied_command;
};

enum class SafetyState : std::uint8_t {
  kNormal,         // controller's request passes (within limits)
  kLockout,        // lockout active or unknown: air-springs to the take-off/landing state
  kStaleData,      // no fresh data or the board does not answer: compressor off, valves closed
  kFaultSafe,      // a sensor or actuator fault: compressor off, vent, until reset
  kDepressurized,  // cabin below the threshold: vent, latched
  kEmergencyStop,  // vent, latched
  kOvervoltage,    // everything off, latched
};
std::string_view to_string(SafetyState state);
// The states whose command stops the seat's own work (everything off, or vented), not the
// controller's or the lockout's.
constexpr bool is_safe_state(SafetyState state) {
  return state != SafetyState::kNormal && state != SafetyState::kLockout;
}

// Bit flags of what is wrong right now (latched ones stay set until reset).
enum Fault : std::uint32_t {
  kFaultNone = 0,
  kFaultOvervoltage = 1u << 0,
  kFaultEmergencyStop = 1u << 1,
  kFaultDepressurization = 1u << 2,
  kFaultStaleMat = 1u << 3,
  kFaultStalePneumatics = 1u << 4,
  kFaultBoardNotAnswering = 1u << 5,
  kFaultOverpressure1 = 1u << 6,
  kFaultOverpressure2 = 1u << 7,
  kFaultFillNoRise1 = 1u << 8,  // compressor running into air-spring 1, pressure not rising
  kFaultFillNoRise2 = 1u << 9,
  kFaultVentNoFall1 = 1u << 10,  // vent open, pressure not falling: stuck sensor or valve
  kFaultVentNoFall2 = 1u << 11,
  kFaultLeak1 = 1u << 12,  // valves closed, pressure falling
  kFaultLeak2 = 1u << 13,
  kFaultDutyLimit = 1u << 14,  // compressor resting after too much on-time
  kFaultLockoutUnknown = 1u << 15,
  kFaultBoardWatchdog = 1u << 16,     // the board reports its own watchdog trip
  kFaultRequestInvalid = 1u << 17,    // the controller asked for fill and vent together, or > 15 V
  kFaultCabinSensorRange = 1u << 18,  // cabin reading outside the MPXHZ6130A's 15..130 kPa
  kFaultCabinSensorStuck = 1u << 19,  // cabin reading unchanged for cabin_stuck_after_ms
  kFaultMatSensor = 1u << 20,         // mat cells shorted or saturated (SafetyInputs)
  kFaultCalibration = 1u << 21,       // calibration missing or failed (SafetyInputs)
};
// Reported only, the state unchanged (sensing copes): a maintenance procedure runs through them,
// and a missing or failed calibration is what normalization and recalibration repair.
inline constexpr std::uint32_t kReportedOnlyFaults = kFaultMatSensor | kFaultCalibration;
// Names of the set bits, comma-separated ("stale_mat,overpressure_1").
std::string fault_names(std::uint32_t faults);
inline constexpr std::uint32_t kLatchedFaults =
    kFaultOvervoltage | kFaultEmergencyStop | kFaultDepressurization | kFaultFillNoRise1 |
    kFaultFillNoRise2 | kFaultVentNoFall1 | kFaultVentNoFall2 | kFaultLeak1 | kFaultLeak2 |
    kFaultCabinSensorRange | kFaultCabinSensorStuck;

struct SafetyConfig {
  double depressurization_kpa = 55.2;  // thesis §6.3.1
  double repressurized_kpa = 60.0;     // a reset is refused below this
  // The MPXHZ6130A's range (proto::kCabinPressureMinKpa/MaxKpa): beyond it the reading is a
  // wiring or sensor fault, not a pressure.
  double cabin_sensor_min_kpa = 15.0;
  double cabin_sensor_max_kpa = 130.0;
  // A live sensor's reading moves (noise, the pressure controller's hunting, climb and descent);
  // one that stays within cabin_stuck_band_kpa (0: bit for bit) this long is stuck.
  std::int64_t cabin_stuck_after_ms = 600'000;
  double cabin_stuck_band_kpa = 0.0;
  double overvoltage_v = 23.0;                // thesis §6.3.1 (24 V absolute maximum)
  double overpressure_gauge_kpa = 6.0;        // air-spring limit (thesis: 0 to 6 kPa)
  double overpressure_clear_kpa = 5.5;        // hysteresis before filling is allowed again
  std::int64_t stale_after_ms = 200;          // 5 periods at 25 Hz
  std::int64_t board_silent_after_ms = 500;   // commands not echoed by a v1 board
  std::int64_t lockout_unknown_after_ms = 0;  // (the agent decides "known"; here for clarity)
  double ttl_gauge_kpa = 0.3;                 // take-off/landing state: air-springs empty
  // Actuator fault detection.
  std::uint8_t fill_check_min_volts = 6;  // below this the pump may not beat the foam load
  std::int64_t fill_check_window_ms = 8000;
  double fill_min_rise_kpa = 0.1;  // in the window
  // Long: a loaded air-spring keeps its pressure while its membrane comes down under the back.
  std::int64_t vent_check_window_ms = 10000;
  double vent_check_min_gauge_kpa = 1.0;  // only judged when there is pressure to lose
  double vent_min_fall_kpa = 0.2;
  std::int64_t leak_check_window_ms = 10000;
  double leak_max_fall_kpa = 0.5;  // with all of its valves closed, in the window
  double leak_check_min_gauge_kpa = 1.0;
  // Compressor duty: continuous and windowed limits, then a rest.
  std::int64_t compressor_max_continuous_ms = 30000;
  std::int64_t compressor_window_ms = 300000;
  double compressor_max_duty = 0.5;
  std::int64_t compressor_rest_ms = 30000;

  // Empty if consistent; else what is wrong, one problem per entry.
  std::vector<std::string> validate() const;
};

struct SafetyEvent {
  std::int64_t t_ms = 0;
  SafetyState from = SafetyState::kNormal;
  SafetyState to = SafetyState::kNormal;
  std::uint32_t faults_set = 0;      // newly raised in this update
  std::uint32_t faults_cleared = 0;  // cleared in this update
  std::string cause;                 // in words, with the values that caused it
};

struct SafetyDecision {
  ActuatorCommand command;
  SafetyState state = SafetyState::kLockout;
  std::uint32_t faults = 0;
  bool adjustments_allowed = false;  // false: the controller and manual changes are refused
  // Lockout: the seq this seat has taken on (compressor stopped in this very command), and
  // whether the air-springs are physically at the take-off/landing state.
  std::optional<std::uint32_t> acked_lockout_seq;
  bool lockout_compliant = false;
  std::vector<SafetyEvent> events;  // transitions in this update (usually none)
};

class SafetySupervisor {
 public:
  explicit SafetySupervisor(SafetyConfig config);  // throws std::invalid_argument if invalid
  const SafetyDecision& update(const SafetyInputs& in, const ActuatorCommand& request);
  const SafetyDecision& last() const { return decision_; }
  const SafetyConfig& config() const { return config_; }
  std::int64_t compressor_on_ms_in_window() const;

 private:
  struct SpringWatch {
    std::int64_t since_ms = -1;  // start of the current observation, -1 if none
    double start_kpa = 0;
  };
  enum class Mode : std::uint8_t { kIdle, kFilling, kVenting, kHolding };

  // Raise or clear a fault; the cause is only built (and logged) when the fault changes, so the
  // steady state allocates nothing.
  template <typename Cause>
  void raise(std::uint32_t fault, Cause&& cause) {
    if ((faults_ & fault) != 0) return;
    faults_ |= fault;
    note(cause());
  }
  template <typename Cause>
  void clear(std::uint32_t fault, Cause&& cause) {
    if ((faults_ & fault) == 0) return;
    faults_ &= ~fault;
    note(cause());
  }
  void note(const std::string& cause);
  void check_supply_and_cabin(const SafetyInputs& in);
  void check_cabin_sensor(const SafetyInputs& in);
  void check_sensing(const SafetyInputs& in);
  bool cabin_in_range(double kpa) const;
  void check_freshness(const SafetyInputs& in);
  void check_springs(const SafetyInputs& in);
  void check_duty(const SafetyInputs& in);
  void handle_reset(const SafetyInputs& in);
  ActuatorCommand sanitise(const ActuatorCommand& request);
  SafetyState choose_state(const SafetyInputs& in) const;

  SafetyConfig config_;
  SafetyDecision decision_;
  std::uint32_t faults_ = 0;
  std::uint32_t faults_before_ = 0;
  std::string pending_cause_;
  SafetyState state_ = SafetyState::kLockout;
  ActuatorCommand previous_command_;
  std::int64_t previous_ms_ = 0;
  bool started_ = false;
  std::array<SpringWatch, 2> watch_{};
  // Air-spring pressures low-passed for the fault checks: one reading carries ADC steps of
  // 0.125 kPa and sensor noise, which would fake a stalled pump or a leak.
  std::array<double, 2> filtered_kpa_{};
  bool filter_started_ = false;
  std::array<Mode, 2> mode_{Mode::kIdle, Mode::kIdle};
  std::int64_t compressor_on_since_ms_ = -1;
  std::int64_t compressor_rest_until_ms_ = -1;
  // Compressor on-time per second over the duty window: a ring, no allocation per update.
  std::vector<std::uint16_t> duty_ms_per_s_;
  std::int64_t duty_head_s_ = 0;
  std::int64_t duty_total_ms_ = 0;
  std::int64_t board_seq_mismatch_since_ms_ = -1;
  // Stuck cabin sensor: the reading the current run started at, and since when (-1: none).
  double cabin_run_kpa_ = 0;
  std::int64_t cabin_run_since_ms_ = -1;
};

}  // namespace safety
