#include "agent/agent_config.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <vector>

#include "common/config_table.hpp"
#include "common/unit_serial.hpp"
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

using Table = common::ConfigTable<AgentConfig>;
using common::closed;
using common::left_open;
using common::open_both;
using common::right_open;

// A phase is held at most this long (an hour: a technician's bench run is minutes).
constexpr double kMaxPhaseMs = 3'600'000.0;
// The FSR 402's F_max (docs/sensing.md): no rig load above it.
constexpr double kMaxRigLoadN = 98.1;
// The safety windows and timeouts: at most a day.
constexpr double kDayMs = 86'400'000.0;
// Cost weights have no natural ceiling; this one only catches a typo's extra zeros.
constexpr double kBigWeight = 1e6;

// Each value with the word its enum's to_string gives it.
template <typename E>
std::vector<std::pair<std::string, E>> spelled(std::initializer_list<E> values) {
  std::vector<std::pair<std::string, E>> out;
  for (const E value : values) out.emplace_back(std::string(to_string(value)), value);
  return out;
}

// Every key of the file, in the order of the defaults document (`seat-agent --print-config`).
Table make_table() {
  const auto controller = [](auto member) { return common::at(&AgentConfig::controller, member); };
  const auto supervisor = [](auto member) { return common::at(&AgentConfig::safety, member); };
  const auto lockout = [](auto member) { return common::at(&AgentConfig::lockout, member); };
  const auto paths = [](auto member) { return common::at(&AgentConfig::paths, member); };
  const auto cabin = [](auto member) { return common::at(&AgentConfig::cabin, member); };
  const auto maintenance = [](auto member) {
    return common::at(&AgentConfig::maintenance, member);
  };
  const auto zero_check = [](auto member) {
    return common::at(&AgentConfig::maintenance, &MaintenanceConfig::zero_check, member);
  };
  const auto normalization = [](auto member) {
    return common::at(&AgentConfig::maintenance, &MaintenanceConfig::normalization, member);
  };
  const auto preconditioning = [](auto member) {
    return common::at(&AgentConfig::maintenance, &MaintenanceConfig::preconditioning, member);
  };
  const auto recalibration = [](auto member) {
    return common::at(&AgentConfig::maintenance, &MaintenanceConfig::recalibration, member);
  };
  const auto logging = [](auto member) { return common::at(&AgentConfig::logging, member); };
  const auto control = [](auto member) { return common::at(&AgentConfig::control_groups, member); };
  const auto recording = [](auto member) { return common::at(&AgentConfig::recording, member); };
  using C = ControllerConfig;
  using S = safety::SafetyConfig;
  using Reference = NormalizationOptions::Reference;
  namespace v1 = firmware_bridge::v1;

  return Table(
      {
          Table::text("seat_id", &AgentConfig::seat_id,
                      "1 to 3 digits and a letter A-K in upper case; required here or by "
                      "`--seat-id`")
              .example("12C"),
          Table::text("unit_serial", &AgentConfig::unit_serial,
                      "the seat unit's serial number (upper-case letters, digits, '-'; at most "
                      "32): its calibration sets carry it and the hub records where it is "
                      "installed; empty: not named, the hub keeps sets by seat position only")
              .example("SU-2231-0457"),
          Table::path("device", &AgentConfig::device,
                      "the board's serial device or pty; required here or by `--device`")
              .example("/dev/ttyUSB0"),
          Table::choice(
              "protocol", &AgentConfig::protocol,
              spelled({firmware_bridge::Protocol::kThesis, firmware_bridge::Protocol::kV1}),
              "the board's line protocol"),
          Table::number("baud", &AgentConfig::baud, closed(0, 4'000'000), "baud",
                        "line rate; 0: the protocol's default (thesis 2400, v1 115200)"),
          Table::number("rate_hz", &AgentConfig::rate_hz, closed(kMinRateHz, kMaxRateHz), "Hz",
                        "the board's frame rate: the loop's tick period"),
          Table::number("watchdog_ms", &AgentConfig::watchdog_ms,
                        closed(v1::kMinWatchdogMs, v1::kMaxWatchdogMs), "ms",
                        "v1: sent in every command, the board goes safe without one for this "
                        "long; at least two frame periods"),
          Table::number("stale_after_ms", &AgentConfig::stale_after_ms, closed(1, 2000), "ms",
                        "no good frame for this long: link stale, supervisor `stale_data`; at "
                        "least two frame periods (the rate, or what the line carries if slower: a "
                        "thesis line at 2400 baud takes ~2 s, so use 115200)"),
          Table::path("mat", &AgentConfig::mat_file,
                      "mat file (`mat::MatSpec::load`); empty: the embedded thesis mat"),
          Table::path("calibration", &AgentConfig::calibration_file,
                      "calibration-set file; empty, or no such file: the mat's factory default "
                      "until the hub's stored set arrives (see \"Calibration at start-up\"); a "
                      "file there but unreadable or invalid is an error"),
          Table::boolean(
              "sensing.creep",
              common::at(&AgentConfig::sensing, &SensingConfig::creep, &CreepGateConfig::enabled),
              "thesis Eq. 3-40 creep gate on or off"),
          Table::choice("controller.mode", &AgentConfig::initial_mode,
                        spelled({ControlMode::kOff, ControlMode::kAuto, ControlMode::kManual,
                                 ControlMode::kThesisP}),
                        "the initial control mode"),
          Table::number("controller.manual_level", &AgentConfig::initial_manual_level,
                        closed(0, 100), "",
                        "the initial manual level, at most `controller.manual_levels`"),
          Table::number("controller.deadband_kpa", controller(&C::deadband_kpa), closed(0, 2),
                        "kPa", "hold within this (one pressure ADC count is 0.125 kPa)"),
          Table::number("controller.vent_hysteresis_kpa", controller(&C::vent_hysteresis_kpa),
                        closed(0, 2), "kPa", "a vent closes once the error is back within this"),
          Table::number("controller.start_filter_s", controller(&C::start_filter_s), closed(0, 5),
                        "s", "a fill or vent starts on the error averaged over this"),
          Table::number("controller.kp_volts_per_kpa", controller(&C::kp_volts_per_kpa),
                        closed(0, 100), "V/kPa", "the pressure loop's proportional gain"),
          Table::number("controller.ki_volts_per_kpa_s", controller(&C::ki_volts_per_kpa_s),
                        closed(0, 100), "V/(kPa s)", "the pressure loop's integral gain"),
          Table::number("controller.integrator_limit_volts", controller(&C::integrator_limit_volts),
                        closed(0, 15), "V", "the integral term's bound"),
          Table::number("controller.min_run_volts", controller(&C::min_run_volts), closed(0, 15),
                        "V", "below this the pump does not move air against the load"),
          Table::number("controller.volts_slew_per_s", controller(&C::volts_slew_per_s),
                        left_open(0, 1000), "V/s", "compressor volts change at most this fast"),
          Table::number("controller.setpoint_rate_kpa_per_s",
                        controller(&C::setpoint_rate_kpa_per_s), left_open(0, 100), "kPa/s",
                        "set-points move at most this fast (gentle for the passenger)"),
          Table::number("controller.max_setpoint_kpa", controller(&C::max_setpoint_kpa),
                        left_open(0, 6), "kPa",
                        "the highest set-point, below the supervisor's 6 kPa vent limit"),
          Table::boolean("controller.auto_fills_at_full_volts",
                         controller(&C::auto_fills_at_full_volts),
                         "automatic mode fills at 15 V and closes at the set-point; false: on the "
                         "PI, as manual mode does (decision 043)"),
          Table::number("controller.sweep_down_kpa", controller(&C::sweep_down_kpa), closed(0, 6),
                        "kPa", "a restarted search first sweeps down this far"),
          Table::number("controller.passed_span_kpa", controller(&C::passed_span_kpa),
                        left_open(0, 6), "kPa",
                        "the cost above its best by `overshoot_margin` over this much pressure "
                        "past the best: the search has passed the optimum"),
          Table::number("controller.overshoot_margin", controller(&C::overshoot_margin),
                        closed(0, kBigWeight), "",
                        "cost (BRD% points) above the best that counts as past it"),
          Table::number("controller.box_weight", controller(&C::box_weight), closed(0, kBigWeight),
                        "", "cost per unit of share-distance from the box"),
          Table::number("controller.peak_weight", controller(&C::peak_weight),
                        closed(0, kBigWeight), "", "cost per kPa of peak above `peak_soft_kpa`"),
          Table::number("controller.peak_soft_kpa", controller(&C::peak_soft_kpa), closed(0, 1000),
                        "kPa", "the peak the cost starts to weigh"),
          Table::number("controller.peak_guard_kpa", controller(&C::peak_guard_kpa), closed(0, 40),
                        "kPa", "a sweep stops going up once the measured peak reaches this"),
          Table::number("controller.min_gain_cost", controller(&C::min_gain_cost), closed(0, 100),
                        "", "a best must beat the search's start by this to be taken"),
          Table::number("controller.brd_tolerance", controller(&C::brd_tolerance), closed(0, 100),
                        "BRD% points",
                        "a best's BRD% must also be no worse than the start's plus this"),
          Table::number("controller.robust_span_kpa", controller(&C::robust_span_kpa), closed(0, 2),
                        "kPa", "a point's cost is the worst within this of it (0: off)"),
          Table::number("controller.peak_limit_kpa", controller(&C::peak_limit_kpa), closed(0, 40),
                        "kPa", "the thesis's limit for every cell"),
          Table::number("controller.peak_rise_kpa", controller(&C::peak_rise_kpa), closed(0, 5),
                        "kPa",
                        "a passenger's own peak over `peak_limit_kpa` plus this at a search's "
                        "start is not the seat's doing: no guard"),
          Table::number("controller.restart_brd_change", controller(&C::restart_brd_change),
                        left_open(0, kBigWeight), "",
                        "a sustained BRD% change (points) this large restarts the search"),
          Table::number(
              "controller.restart_share_change", controller(&C::restart_share_change),
              left_open(0, 1), "",
              "a sustained change of the lumbar region share this large restarts the search"),
          Table::number(
              "controller.restart_load_change", controller(&C::restart_load_change),
              left_open(0, 1), "",
              "a sustained change of the mat's total force (fraction) restarts the search"),
          Table::number(
              "controller.restart_cop_change_m", controller(&C::restart_cop_change_m),
              left_open(0, 1), "m",
              "a sustained move of the centre of pressure along the spine restarts the search"),
          Table::number("controller.restart_after_ms", controller(&C::restart_after_ms),
                        closed(0, 600'000), "ms",
                        "how long a change must last to restart the search"),
          Table::number("controller.manual_levels", controller(&C::manual_levels), closed(1, 100),
                        "", "the number of manual levels"),
          Table::number("controller.thesis_kp_volts_per_kpa",
                        controller(&C::thesis_kp_volts_per_kpa), closed(0, 100), "V/kPa",
                        "`thesis-p`: the thesis baseline's gain"),
          Table::number("controller.thesis_setpoint_gain_kpa",
                        controller(&C::thesis_setpoint_gain_kpa), closed(0, 1000), "kPa",
                        "`thesis-p`: set-point per unit of lumbar-share error"),
          Table::number("safety.depressurization_kpa", supervisor(&S::depressurization_kpa),
                        open_both(15, 101.325), "kPa",
                        "cabin pressure below this: depressurized (thesis §6.3.1)"),
          Table::number("safety.repressurized_kpa", supervisor(&S::repressurized_kpa),
                        closed(15, 101.325), "kPa", "a reset is refused below this"),
          Table::number("safety.cabin_stuck_after_ms", supervisor(&S::cabin_stuck_after_ms),
                        left_open(0, kDayMs), "ms",
                        "the cabin sensor unchanged this long: stuck, not used, vent"),
          Table::number("safety.cabin_stuck_band_kpa", supervisor(&S::cabin_stuck_band_kpa),
                        right_open(0, 1), "kPa",
                        "readings within this count as unchanged (0: bit for bit)"),
          Table::number("safety.overvoltage_v", supervisor(&S::overvoltage_v), left_open(0, 24),
                        "V",
                        "supply above this: over-voltage (thesis §6.3.1; 24 V absolute maximum)"),
          Table::number("safety.overpressure_gauge_kpa", supervisor(&S::overpressure_gauge_kpa),
                        left_open(0, 6), "kPa", "air-spring limit (thesis: 0 to 6 kPa)"),
          Table::number("safety.overpressure_clear_kpa", supervisor(&S::overpressure_clear_kpa),
                        left_open(0, 6), "kPa", "filling is allowed again below this"),
          Table::number("safety.board_silent_after_ms", supervisor(&S::board_silent_after_ms),
                        left_open(0, 60'000), "ms",
                        "commands not echoed by a v1 board for this long: `board_not_answering`"),
          Table::number("safety.ttl_gauge_kpa", supervisor(&S::ttl_gauge_kpa), right_open(0, 1),
                        "kPa",
                        "take-off/landing state: the air-springs count as empty at or below this"),
          Table::number("safety.fill_check_min_volts", supervisor(&S::fill_check_min_volts),
                        closed(0, 15), "V",
                        "fills below this are not judged (the pump may not beat the foam load)"),
          Table::number("safety.fill_check_window_ms", supervisor(&S::fill_check_window_ms),
                        left_open(0, kDayMs), "ms", "a fill must raise the pressure within this"),
          Table::number(
              "safety.fill_min_rise_kpa", supervisor(&S::fill_min_rise_kpa), closed(0, 6), "kPa",
              "a fill must raise the pressure by at least this in `fill_check_window_ms`"),
          Table::number("safety.vent_check_window_ms", supervisor(&S::vent_check_window_ms),
                        left_open(0, kDayMs), "ms",
                        "a vent must lower the pressure within this (long: a loaded air-spring "
                        "keeps its pressure while its membrane comes down)"),
          Table::number("safety.vent_check_min_gauge_kpa", supervisor(&S::vent_check_min_gauge_kpa),
                        closed(0, 6), "kPa", "vents are judged only above this"),
          Table::number(
              "safety.vent_min_fall_kpa", supervisor(&S::vent_min_fall_kpa), closed(0, 6), "kPa",
              "a vent must lower the pressure by at least this in `vent_check_window_ms`"),
          Table::number("safety.leak_check_window_ms", supervisor(&S::leak_check_window_ms),
                        left_open(0, kDayMs), "ms", "the window of the leak check"),
          Table::number("safety.leak_max_fall_kpa", supervisor(&S::leak_max_fall_kpa), closed(0, 6),
                        "kPa",
                        "an air-spring with its valves closed may lose at most this in "
                        "`leak_check_window_ms`"),
          Table::number("safety.leak_check_min_gauge_kpa", supervisor(&S::leak_check_min_gauge_kpa),
                        closed(0, 6), "kPa", "leaks are judged only above this"),
          Table::number("safety.compressor_max_continuous_ms",
                        supervisor(&S::compressor_max_continuous_ms), left_open(0, kDayMs), "ms",
                        "the compressor's longest continuous run"),
          Table::number("safety.compressor_window_ms", supervisor(&S::compressor_window_ms),
                        closed(1000, 3'600'000), "ms", "the window of the compressor's duty limit"),
          Table::number("safety.compressor_max_duty", supervisor(&S::compressor_max_duty),
                        left_open(0, 1), "",
                        "the compressor's largest share of on-time in `compressor_window_ms`"),
          Table::number("safety.compressor_rest_ms", supervisor(&S::compressor_rest_ms),
                        left_open(0, kDayMs), "ms", "the compressor's rest after either limit"),
          Table::choice("lockout.source", lockout(&LockoutConfig::source),
                        spelled({LockoutSource::kLocal, LockoutSource::kHub}),
                        "`local`: the control socket; `hub`: the cabin hub over DDS (starts the "
                        "DDS cabin link)"),
          Table::choice("lockout.initially", lockout(&LockoutConfig::initially),
                        spelled({InitialLockout::kUnknown, InitialLockout::kLocked,
                                 InitialLockout::kUnlocked}),
                        "the lockout before anybody sets it (`unknown` is held locked); must be "
                        "`unknown` with `hub`"),
          Table::choice(
              "lockout.reason", lockout(&LockoutConfig::reason),
              spelled({safety::LockoutReason::kNone, safety::LockoutReason::kTaxi,
                       safety::LockoutReason::kTakeoff, safety::LockoutReason::kLanding,
                       safety::LockoutReason::kTurbulence, safety::LockoutReason::kEmergency,
                       safety::LockoutReason::kCrew, safety::LockoutReason::kUnknown}),
              "the reason of an initial `locked`"),
          Table::path("paths.status_file", paths(&PathsConfig::status_file),
                      "`{seat}` is the seat id; empty: no status file"),
          Table::path("paths.control_socket", paths(&PathsConfig::control_socket),
                      "`{seat}` is the seat id; at most 107 bytes; the default's directory is made "
                      "0750 if missing, refused if looser or another user's"),
          Table::number("paths.status_period_ms", paths(&PathsConfig::status_period_ms),
                        closed(50, 60'000), "ms", "the status file's rewrite period"),
          Table::number("cabin.domain_id", cabin(&CabinConfig::domain_id), closed(0, 232), "",
                        "the cabin's DDS domain (`--domain` overrides); used with "
                        "`lockout.source` `hub`"),
          Table::choice("cabin.dds_profile", cabin(&CabinConfig::dds_profile),
                        spelled({DdsProfile::kLoopback, DdsProfile::kCabin}),
                        "`loopback` (`cabin_loopback`: UDP on 127.0.0.1, tests and laptops) or "
                        "`cabin` (`cabin_network`: UDP on the cabin network and shared memory)"),
          Table::path("cabin.profiles_file", cabin(&CabinConfig::profiles_file),
                      "Fast DDS XML profiles (`proto/config/cabin-dds.xml`); empty: "
                      "`$FASTRTPS_DEFAULT_PROFILES_FILE`, else the code defaults (equal to the "
                      "file)"),
          Table::number("cabin.hub_silence_ms", cabin(&CabinConfig::hub_silence_ms),
                        closed(200, 60'000), "ms",
                        "no `CabinState` for this long: lockout unknown, the seat is held locked"),
          Table::path("cabin.outbox", cabin(&CabinConfig::outbox),
                      "the outbox of maintenance records and calibration sets; `{seat}` is the "
                      "seat id; synced on every record; its directory is made at start if missing"),
          Table::path("cabin.security_dir", cabin(&CabinConfig::security_dir),
                      "the seat's node directory made by `cabin-pki` (DDS Security; `{seat}` is "
                      "the seat id; `--security` overrides); needed with `lockout.source` `hub` "
                      "unless `--insecure`"),
          Table::choice("cabin.discovery", cabin(&CabinConfig::discovery),
                        spelled({CabinDiscovery::kSimple, CabinDiscovery::kClient,
                                 CabinDiscovery::kHubPeers}),
                        "`simple`: the seat finds every node; `hub_peers`: it announces itself "
                        "to the hub's nodes in `discovery_servers` only and finds (and "
                        "authenticates) those only; `client`: a client of `discovery_servers`, "
                        "it finds the hub only, not with DDS Security on Fast DDS 2.9 "
                        "(docs/cabin-network.md \"Discovery\"); `--discovery` overrides"),
          Table::text("cabin.discovery_servers", cabin(&CabinConfig::discovery_servers),
                      "`address:port` comma-separated: with `client` the cabin's discovery "
                      "servers in server-id order, with `hub_peers` the hub's nodes (the hub, "
                      "a backup), as the hub's `dds.discovery_servers`; needed with either; "
                      "`--discovery-servers` overrides"),
          Table::names("control.read_groups", control(&common::PermissionGroups::read),
                       "group name",
                       "groups that may read (`status`); empty: anyone who can connect may; not "
                       "empty: only these and the levels above"),
          Table::names("control.crew_groups", control(&common::PermissionGroups::crew),
                       "group name",
                       "groups that may also set the lockout, the mode and level, and stop the "
                       "seat (`estop`)"),
          Table::names("control.maintenance_groups",
                       control(&common::PermissionGroups::maintenance), "group name",
                       "groups that may do everything: also maintenance procedures, `reset`, "
                       "`record`; root and the agent's own user always may"),
          Table::path("recording.directory", recording(&RecordingConfig::directory),
                      "`record` writes only here (`{seat}`: the seat id); a path that leaves it "
                      "(elsewhere, `..`, a symlink) is refused"),
          Table::number("recording.max_bytes", recording(&RecordingConfig::max_bytes),
                        closed(1024, 1e12), "bytes",
                        "a recording stops at this size (status `recording.stopped`)"),
          Table::path("maintenance.rig_device", maintenance(&MaintenanceConfig::rig_device),
                      "the technician's rig's serial line (see \"Maintenance\"); empty: no rig, "
                      "only the zero check runs; not `device`"),
          Table::number("maintenance.rig_baud", maintenance(&MaintenanceConfig::rig_baud),
                        closed(1200, 4'000'000), "baud", "the rig's line rate (a pty ignores it)"),
          Table::number("maintenance.rig_timeout_ms",
                        maintenance(&MaintenanceConfig::rig_timeout_ms), closed(100, 60'000), "ms",
                        "no answer from the rig for this long: the procedure fails; an answer "
                        "includes the actuator's ramp (12.5 N at 20 N/s: 0.6 s)"),
          Table::path("maintenance.calibration_out",
                      maintenance(&MaintenanceConfig::calibration_out),
                      "where a set that passed a normalization or recalibration, or came from the "
                      "hub, is saved (`{seat}`: the seat id); empty: applied, not saved; point "
                      "`calibration` at it"),
          Table::number("maintenance.zero_check.settle_ms",
                        zero_check(&ZeroCheckOptions::settle_ms), closed(0, kMaxPhaseMs), "ms",
                        "the empty-seat check: settling time before measuring"),
          Table::number("maintenance.zero_check.measure_ms",
                        zero_check(&ZeroCheckOptions::measure_ms), left_open(0, kMaxPhaseMs), "ms",
                        "the empty-seat check: averaging time"),
          Table::number("maintenance.zero_check.threshold_us",
                        zero_check(&ZeroCheckOptions::threshold_us), left_open(0, 1000), "uS",
                        "a sensor's mean conductance must stay below this"),
          Table::number("maintenance.normalization.settle_ms",
                        normalization(&NormalizationOptions::settle_ms), closed(0, kMaxPhaseMs),
                        "ms", "per load point: settling time before measuring"),
          Table::number("maintenance.normalization.measure_ms",
                        normalization(&NormalizationOptions::measure_ms), left_open(0, kMaxPhaseMs),
                        "ms", "per load point: averaging time"),
          Table::increasing_numbers("maintenance.normalization.load_points_n",
                                    normalization(&NormalizationOptions::load_points_n),
                                    closed(0.01, kMaxRigLoadN), "N", 1, "the rig's uniform loads"),
          Table::choice("maintenance.normalization.reference",
                        normalization(&NormalizationOptions::reference),
                        {{"known_load", Reference::kKnownLoad}, {"mat_mean", Reference::kMatMean}},
                        "`known_load`: the rig's load cell; `mat_mean`: the thesis's relative "
                        "f_mean"),
          Table::number("maintenance.preconditioning.cycles",
                        preconditioning(&PreconditioningOptions::cycles), closed(4, 100), "",
                        "load cycles on every sensor"),
          Table::number("maintenance.preconditioning.low_n",
                        preconditioning(&PreconditioningOptions::low_n), closed(0, kMaxRigLoadN),
                        "N", "a cycle's low load, below `high_n`"),
          Table::number("maintenance.preconditioning.high_n",
                        preconditioning(&PreconditioningOptions::high_n),
                        left_open(0, kMaxRigLoadN), "N", "a cycle's high load"),
          Table::number("maintenance.preconditioning.hold_ms",
                        preconditioning(&PreconditioningOptions::hold_ms),
                        left_open(0, kMaxPhaseMs), "ms", "each load held this long"),
          Table::number("maintenance.preconditioning.settle_ms",
                        preconditioning(&PreconditioningOptions::settle_ms), closed(0, kMaxPhaseMs),
                        "ms", "settle before each reading"),
          Table::number("maintenance.recalibration.settle_ms",
                        recalibration(&RecalibrationOptions::settle_ms), closed(0, kMaxPhaseMs),
                        "ms", "per load: settling time before measuring"),
          Table::number("maintenance.recalibration.measure_ms",
                        recalibration(&RecalibrationOptions::measure_ms), left_open(0, kMaxPhaseMs),
                        "ms", "per load: averaging time"),
          // The cubic fit needs at least 5 ramp points (RecalibrationProcedure).
          Table::increasing_numbers("maintenance.recalibration.ramp_loads_n",
                                    recalibration(&RecalibrationOptions::ramp_loads_n),
                                    closed(0.01, kMaxRigLoadN), "N", 5,
                                    "the actuator's loads on each curve's reference sensor (a "
                                    "cubic fit)"),
          Table::increasing_numbers("maintenance.recalibration.assign_loads_n",
                                    recalibration(&RecalibrationOptions::assign_loads_n),
                                    closed(0.01, kMaxRigLoadN), "N", 1,
                                    "the uniform loads each sensor's curve is chosen at"),
          Table::choice(
              "logging.level", logging(&LoggingConfig::level),
              spelled({LogLevel::kDebug, LogLevel::kInfo, LogLevel::kWarn, LogLevel::kError}),
              "the lowest level logged"),
          Table::choice("logging.format", logging(&LoggingConfig::format),
                        {{"json", LogFormat::kJson}, {"text", LogFormat::kText}},
                        "one JSON object per line, or `key=value` text"),
      },
      common::Wording::kSentences,
      {{"safety.stale_after_ms", "set the top-level stale_after_ms"},
       {"safety.lockout_unknown_after_ms",
        "the agent decides when the lockout is known (lockout section)"}});
}

const Table& table() {
  static const Table kTable = make_table();
  return kTable;
}

// Throws ConfigError naming the key.
using Fail = std::function<void(const std::string& key, const std::string& what)>;

// Runs a step of the table (read or check) with `where` (the file, or the caller's name) in front
// of its messages.
void table_checked(const std::string& where, const std::function<void()>& apply) {
  try {
    apply();
  } catch (const common::ParameterError& error) {
    throw ConfigError(where + ": " + error.path() + ": " + error.problem());
  }
}

std::string seat_id_problem(const std::string& id) {
  return "\"" + id + "\" is not a seat id (1 to 3 digits and a letter A-K in upper case, e.g. 12C)";
}

// The checks between keys a file must pass, after the table (and again after command-line
// overrides): each names the key it blames. fail throws.
void check_cross_keys(const AgentConfig& config, const Fail& fail) {
  try {  // a group name that is not on this host would lock its members out silently
    (void)common::PermissionPolicy::resolve(config.control_groups, "control.", 0);
  } catch (const common::ParameterError& e) {
    fail(e.path(), e.problem());
  }
  const ControllerConfig& c = config.controller;
  if (config.initial_manual_level > c.manual_levels) {
    fail("controller.manual_level", std::to_string(config.initial_manual_level) +
                                        " is above controller.manual_levels (" +
                                        std::to_string(c.manual_levels) + ")");
  }
  if (const auto problems = c.validate(); !problems.empty()) fail("controller", problems.front());
  const PreconditioningOptions& p = config.maintenance.preconditioning;
  if (!(p.low_n < p.high_n)) {
    fail("maintenance.preconditioning.low_n",
         number_text(p.low_n) + " N must be below maintenance.preconditioning.high_n (" +
             number_text(p.high_n) + " N)");
  }
  safety::SafetyConfig s = config.safety;
  s.stale_after_ms = config.stale_after_ms;
  if (const auto problems = s.validate(); !problems.empty()) fail("safety", problems.front());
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

std::string_view to_string(CabinDiscovery discovery) {
  switch (discovery) {
    case CabinDiscovery::kClient:
      return "client";
    case CabinDiscovery::kHubPeers:
      return "hub_peers";
    case CabinDiscovery::kSimple:
      break;
  }
  return "simple";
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
std::string AgentConfig::security_dir() const { return replace_seat(cabin.security_dir, seat_id); }
std::string AgentConfig::calibration_out_path() const {
  return replace_seat(maintenance.calibration_out, seat_id);
}
std::string AgentConfig::recording_directory() const {
  return replace_seat(recording.directory, seat_id);
}
bool AgentConfig::default_control_socket() const {
  return paths.control_socket == PathsConfig{}.control_socket;
}

void AgentConfig::validate(const std::string& where) const {
  const Fail fail = [&](const std::string& key, const std::string& what) {
    throw ConfigError(where + ": " + key + ": " + what);
  };
  if (seat_id.empty()) fail("seat_id", "missing (give --seat-id, e.g. 12C)");
  if (!is_valid_seat_id(seat_id)) fail("seat_id", seat_id_problem(seat_id));
  if (!unit_serial.empty()) {
    if (std::string why = common::unit_serial_problem(unit_serial); !why.empty()) {
      fail("unit_serial", why);
    }
  }
  if (device.empty()) fail("device", "missing (give --device PATH)");
  // The file's ranges hold for values from the command line or from code too.
  table_checked(where, [&] { table().check(*this); });
  check_cross_keys(*this, fail);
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
  if (protocol == firmware_bridge::Protocol::kV1 &&
      static_cast<double>(watchdog_ms) < kMinStalePeriods * period) {
    std::snprintf(text, sizeof text,
                  "%u ms is shorter than two frame periods (%.0f ms): the board would trip its "
                  "watchdog between commands",
                  static_cast<unsigned>(watchdog_ms), kMinStalePeriods * period);
    fail("watchdog_ms", text);
  }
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
    if (cabin.outbox.empty()) fail("cabin.outbox", "must not be empty with lockout.source \"hub\"");
    if (cabin.discovery != CabinDiscovery::kSimple && cabin.discovery_servers.empty()) {
      fail("cabin.discovery_servers",
           "needed with cabin.discovery \"" + std::string(to_string(cabin.discovery)) + "\"");
    }
    if (cabin.security_dir.empty() && !cabin.insecure) {
      fail("cabin.security_dir",
           "missing: the cabin network needs the seat's node directory from cabin-pki "
           "(--security DIR), or --insecure for tests and comparisons");
    }
  }
  // sockaddr_un::sun_path holds 108 bytes including the terminating NUL.
  if (control_socket_path().size() > 107) {
    fail("paths.control_socket", "\"" + control_socket_path() + "\" is longer than 107 bytes");
  }
}

AgentConfig parse_agent_config_keys(std::string_view json_text, const std::string& origin) {
  json document;
  try {
    document = json::parse(json_text);
  } catch (const json::exception& error) {  // parse_error, out_of_range (1e999)
    std::string what = error.what();
    if (const auto at = what.find("] "); at != std::string::npos) what = what.substr(at + 2);
    throw ConfigError(origin + ": invalid JSON: " + what);
  }
  AgentConfig config;
  config.origin = origin;
  table_checked(origin, [&] { table().read(document, config); });
  check_cross_keys(config, [&](const std::string& key, const std::string& what) {
    throw ConfigError(origin + ": " + key + ": " + what);
  });
  config.safety.stale_after_ms = config.stale_after_ms;
  if (!config.seat_id.empty() && !is_valid_seat_id(config.seat_id)) {
    throw ConfigError(origin + ": seat_id: " + seat_id_problem(config.seat_id));
  }
  try {
    config.sensing.validate("sensing");
  } catch (const std::invalid_argument& error) {
    throw ConfigError(origin + ": " + error.what());
  }
  return config;
}

AgentConfig parse_agent_config(std::string_view json_text, const std::string& origin) {
  AgentConfig config = parse_agent_config_keys(json_text, origin);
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

std::string default_agent_config_json() { return table().defaults_json(); }

std::string agent_config_reference_markdown() { return table().reference_markdown(); }

}  // namespace seat_agent
