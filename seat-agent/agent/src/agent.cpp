#include "agent/agent.hpp"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "firmware_bridge/electrical.hpp"
#include "firmware_bridge/thesis_protocol.hpp"
#include "firmware_bridge/v1_protocol.hpp"

namespace seat_agent {
namespace fb = firmware_bridge;

namespace {

// Without a frame for this many periods, on_tick steps on its own (a frame that is merely a
// little late must not cause a second command in the same period).
constexpr double kTickStepPeriods = 1.5;
// Pneumatic channels a frame needs for cabin + both air-springs.
constexpr std::uint8_t kMinPneumaticChannels = 3;
// Sequence numbers at most this far ahead of the first safe one count as "after" it (mod 2^16).
constexpr std::uint16_t kSeqHalfRange = 0x8000;
// A thesis "00" follows one line; the sketch applies it while printing the next one.
constexpr int kThesisLinesToConfirmStop = 2;

// After the rig released its load the FSRs take a moment to read zero again (ramp 20 N/s, then
// the polymer's recovery); contact on the mat before this is not a passenger.
constexpr std::int64_t kContactCheckAfterReleaseMs = 1000;

// A shorted or saturated cell is a mat fault once it lasts this long, and over once it has been
// gone this long: one frame of a cell at full scale is no broken mat, and the fault should not
// flicker with a passenger's weight shifting over a failing cell.
constexpr std::int64_t kMatFaultHoldMs = 1000;

bool needs_rig(MaintenanceKind kind) { return kind != MaintenanceKind::kZeroCheck; }

std::string rig_text(const RigRequest& r) {
  char text[64];
  switch (r.mode) {
    case RigRequest::Mode::kNone:
      return "nothing";
    case RigRequest::Mode::kUniform:
      std::snprintf(text, sizeof text, "%.3f N on every sensor", r.load_n);
      return text;
    case RigRequest::Mode::kSensor:
      std::snprintf(text, sizeof text, "%.3f N on sensor %d", r.load_n, r.sensor_id);
      return text;
  }
  return "?";
}

safety::SafetyConfig safety_config(const AgentConfig& config) {
  safety::SafetyConfig s = config.safety;
  s.stale_after_ms = config.stale_after_ms;
  return s;
}

ControllerConfig controller_config(const AgentConfig& config) {
  ControllerConfig c = config.controller;
  // The thesis link's valve states act on both air-springs together.
  if (config.protocol == fb::Protocol::kThesis) c.coupled_air_springs = true;
  return c;
}

CalibrationSet calibration_of(const AgentConfig& config) {
  return config.calibration ? *config.calibration : CalibrationSet::from_mat(config.mat);
}

EventLevel level_of(const safety::SafetyEvent& event) {
  const bool calm = !safety::is_safe_state(event.to);
  if (event.to == safety::SafetyState::kOvervoltage ||
      event.to == safety::SafetyState::kEmergencyStop ||
      event.to == safety::SafetyState::kDepressurized) {
    return EventLevel::kError;
  }
  return calm && event.faults_set == 0 ? EventLevel::kInfo : EventLevel::kWarn;
}

}  // namespace

std::string_view to_string(AgentLinkState state) {
  switch (state) {
    case AgentLinkState::kDisconnected:
      return "disconnected";
    case AgentLinkState::kConnected:
      return "connected";
    case AgentLinkState::kStale:
      return "stale";
  }
  return "unknown";
}

std::string_view to_string(CalibrationSource source) {
  switch (source) {
    case CalibrationSource::kFactory:
      return "factory";
    case CalibrationSource::kFile:
      return "file";
    case CalibrationSource::kMaintenance:
      return "maintenance";
    case CalibrationSource::kHub:
      return "hub";
  }
  return "unknown";
}

const FieldValue* AgentEvent::field(std::string_view key) const {
  for (const auto& [field_name, value] : fields) {
    if (field_name == key) return &value;
  }
  return nullptr;
}

SeatAgent::SeatAgent(const AgentConfig& config, EventSink events)
    : config_(config),
      events_(std::move(events)),
      pipeline_(config.mat, calibration_of(config), config.sensing),
      controller_(controller_config(config)),
      supervisor_(safety_config(config)) {
  period_ms_ = std::max<std::int64_t>(1, std::llround(config_.frame_period_ms()));
  controller_.set_mode(config_.initial_mode);
  controller_.set_manual_level(config_.initial_manual_level);
  status_.mode = config_.initial_mode;
  status_.manual_level = config_.initial_manual_level;
  switch (config_.lockout.initially) {
    case InitialLockout::kUnknown:
      inputs_.lockout = {};
      break;
    case InitialLockout::kLocked:
      inputs_.lockout = {true, true, config_.lockout.reason, 0};
      break;
    case InitialLockout::kUnlocked:
      inputs_.lockout = {true, false, safety::LockoutReason::kNone, 0};
      break;
  }
  status_.seat_id = config_.seat_id;
  status_.protocol = config_.protocol;
  calibration_status_.source =
      config_.calibration ? CalibrationSource::kFile : CalibrationSource::kFactory;
  calibration_status_.id = pipeline_.calibration().id;
  // A calibration file was configured but is not there: the seat measures on factory curves.
  calibration_missing_ = config_.calibration_file_absent;
}

// What sensing knows of the mat: a cell at full scale or beyond its curve has no measurement.
void SeatAgent::judge_mat(std::int64_t t_ms) {
  const PressureMap& map = pipeline_.map();
  bool bad = false;
  for (const std::uint8_t f : map.flags) bad = bad || (f & (kFlagShorted | kFlagSaturated)) != 0;
  if (bad == mat_fault_) {
    mat_fault_change_since_ms_.reset();
    return;
  }
  if (!mat_fault_change_since_ms_) mat_fault_change_since_ms_ = t_ms;
  if (t_ms - *mat_fault_change_since_ms_ >= kMatFaultHoldMs) {
    mat_fault_ = bad;
    mat_fault_change_since_ms_.reset();
  }
}

void SeatAgent::emit(std::int64_t t_ms, EventLevel level, std::string name,
                     std::vector<std::pair<std::string, FieldValue>> fields) const {
  if (!events_) return;
  events_(AgentEvent{t_ms, level, std::move(name), std::move(fields)});
}

void SeatAgent::log_decision(const safety::SafetyDecision& decision) {
  for (const safety::SafetyEvent& e : decision.events) {
    emit(e.t_ms, level_of(e), "safety",
         {{"from", std::string(safety::to_string(e.from))},
          {"to", std::string(safety::to_string(e.to))},
          {"faults", safety::fault_names(decision.faults)},
          {"set", safety::fault_names(e.faults_set)},
          {"cleared", safety::fault_names(e.faults_cleared)},
          {"cause", e.cause}});
  }
}

void SeatAgent::step(std::int64_t t_ms, const fb::BoardFrame* frame) {
  if (frame != nullptr) {
    ++status_.frames;
    last_frame_ms_ = t_ms;
    inputs_.mat_frame_ms = t_ms;
    metrics_ = compute_metrics(pipeline_.spec(), config_.sensing.metrics,
                               pipeline_.process(*frame, static_cast<double>(t_ms)));
    judge_mat(t_ms);
    if (frame->pneumatic_channels >= kMinPneumaticChannels) {
      const auto kpa = [&](fb::PneumaticChannel channel) {
        return fb::pressure_kpa_from_adc(frame->pressure_adc[static_cast<std::size_t>(channel)]);
      };
      const double cabin = kpa(fb::PneumaticChannel::kCabin);
      pneumatics_.t_ms = static_cast<double>(t_ms);
      pneumatics_.cabin_kpa = cabin;
      pneumatics_.gauge_kpa = {kpa(fb::PneumaticChannel::kAirSpring1) - cabin,
                               kpa(fb::PneumaticChannel::kAirSpring2) - cabin};
      inputs_.pneumatic_ms = t_ms;
      inputs_.cabin_pressure_kpa = cabin;
      inputs_.air_spring_gauge_kpa = pneumatics_.gauge_kpa;
      status_.pneumatics_valid = true;
      status_.inlet_gauge_kpa =
          frame->pneumatic_channels > static_cast<std::uint8_t>(fb::PneumaticChannel::kInlet)
              ? std::optional<double>(kpa(fb::PneumaticChannel::kInlet) - cabin)
              : std::nullopt;
    }
    inputs_.supply_volts =
        frame->supply_adc ? std::optional<double>(fb::supply_volts_from_adc(*frame->supply_adc))
                          : std::nullopt;
    if (frame->status) {
      inputs_.board_applied_command_seq = frame->status->applied_command_seq;
      inputs_.board_watchdog_tripped = frame->status->watchdog_tripped;
      status_.board = *frame->status;
      if (stopping_ && first_safe_seq_ && !frame->status->never_commanded &&
          static_cast<std::uint16_t>(frame->status->applied_command_seq - *first_safe_seq_) <
              kSeqHalfRange &&
          frame->status->valves == 0 && frame->status->compressor_volts == 0) {
        stop_confirmed_ = true;
      }
    }
  }

  // During maintenance the controller is idle and the air-springs are vented, so nothing but the
  // rig presses on the mat; the supervisor still decides what is sent.
  const safety::ActuatorCommand request =
      procedure_ ? safety::ActuatorCommand{safety::kVentBoth, 0}
                 : controller_.update(static_cast<double>(t_ms),
                                      frame != nullptr ? &metrics_ : nullptr, pneumatics_);
  inputs_.now_ms = t_ms;
  inputs_.last_sent_command_seq = last_sent_seq_;
  inputs_.applied_command = thesis_applied_;  // thesis only: both air-springs move together
  inputs_.emergency_stop = emergency_pulse_;
  inputs_.reset_requested = reset_pulse_;
  inputs_.mat_sensor_fault = mat_fault_;
  inputs_.calibration_fault = calibration_missing_ || calibration_failed_;
  const safety::SafetyDecision& decision = supervisor_.update(inputs_, request);
  emergency_pulse_ = false;  // the supervisor latches it
  reset_pulse_ = false;
  log_decision(decision);
  if (decision.adjustments_allowed && !was_allowed_) controller_.restart();
  was_allowed_ = decision.adjustments_allowed;
  check_maintenance(t_ms, frame, decision);

  status_.controller_request = request;
  status_.t_ms = t_ms;
  ++status_.steps;
  last_step_ms_ = t_ms;
  stepped_ = true;
}

std::vector<std::uint8_t> SeatAgent::encode(const safety::ActuatorCommand& command) {
  if (config_.protocol == fb::Protocol::kThesis) {
    // Vent before inflate: the thesis link cannot vent one air-spring while filling the other,
    // and an over-pressure vent must never turn into an inflate of both.
    fb::thesis::ValveCommand thesis = fb::thesis::ValveCommand::kClose;
    thesis_applied_ = safety::ActuatorCommand{};
    if ((command.valves & safety::kVentBoth) != 0) {
      thesis = fb::thesis::ValveCommand::kDeflate;
      thesis_applied_ = safety::ActuatorCommand{safety::kVentBoth, 0};
    } else if (command.compressor_volts > 0) {
      thesis = fb::thesis::ValveCommand::kInflate;
      // MC2 fills both at its own level; the sketch has no volts on the wire (the full 15 V is
      // what the simulated MC2 runs, and what the fill check must assume).
      thesis_applied_ = safety::ActuatorCommand{
          static_cast<std::uint8_t>(safety::kInlet | safety::kFill[0] | safety::kFill[1]),
          fb::kMaxCompressorVolts};
    }
    const std::array<std::uint8_t, 2> bytes = fb::thesis::encode_command(thesis);
    return {bytes.begin(), bytes.end()};
  }
  fb::v1::Command v1;
  v1.seq = next_seq_++;
  v1.valves = command.valves;
  v1.compressor_volts = command.compressor_volts;
  v1.watchdog_ms = config_.watchdog_ms;
  last_sent_seq_ = v1.seq;
  status_.command_seq = v1.seq;
  return fb::v1::encode_command(v1);
}

std::vector<std::uint8_t> SeatAgent::command_bytes() {
  const safety::ActuatorCommand command =
      stopping_ ? safety::ActuatorCommand{} : supervisor_.last().command;
  std::vector<std::uint8_t> bytes = encode(command);
  if (stopping_ && !first_safe_seq_ && config_.protocol == fb::Protocol::kV1) {
    first_safe_seq_ = last_sent_seq_;
  }
  status_.command = command;
  ++status_.commands;
  return bytes;
}

std::vector<std::uint8_t> SeatAgent::on_frame(const fb::BoardFrame& frame, std::int64_t t_ms) {
  const bool confirmed_before = stop_confirmed_;
  step(t_ms, &frame);
  if (stopping_ && config_.protocol == fb::Protocol::kThesis &&
      ++thesis_lines_since_stop_ >= kThesisLinesToConfirmStop) {
    stop_confirmed_ = true;
  }
  // v1: once the board shows the safe command, the last command sent stays the one it shows.
  if (stop_confirmed_ && (confirmed_before || config_.protocol == fb::Protocol::kV1)) return {};
  return command_bytes();
}

std::vector<std::uint8_t> SeatAgent::on_tick(std::int64_t t_ms) {
  if (stepped_ && static_cast<double>(t_ms - last_step_ms_) <
                      kTickStepPeriods * static_cast<double>(period_ms_)) {
    return {};
  }
  return step_now(t_ms);
}

std::vector<std::uint8_t> SeatAgent::step_now(std::int64_t t_ms) {
  step(t_ms, nullptr);
  if (config_.protocol == fb::Protocol::kThesis || status_.link == AgentLinkState::kDisconnected) {
    return {};
  }
  return command_bytes();
}

void SeatAgent::on_link_state(AgentLinkState state, std::string_view why, std::int64_t t_ms) {
  if (procedure_ && state != AgentLinkState::kConnected) {
    end_maintenance(t_ms, "board link " + std::string(to_string(state)) + ": " + std::string(why));
  }
  const AgentLinkState before = status_.link;
  status_.link = state;
  status_.link_reason = std::string(why);
  if (before == AgentLinkState::kDisconnected && state != AgentLinkState::kDisconnected) {
    pipeline_.reset();  // a new stream: creep and fault history do not carry over
  }
  emit(t_ms, state == AgentLinkState::kConnected ? EventLevel::kInfo : EventLevel::kWarn, "link",
       {{"from", std::string(to_string(before))},
        {"to", std::string(to_string(state))},
        {"cause", std::string(why)}});
}

CommandResult SeatAgent::set_lockout(bool active, safety::LockoutReason reason,
                                     std::optional<std::uint32_t> seq, std::string_view origin) {
  local_lockout_seq_ = seq ? *seq : local_lockout_seq_ + 1;
  inputs_.lockout = {true, active, active ? reason : safety::LockoutReason::kNone,
                     local_lockout_seq_};
  emit(status_.t_ms, EventLevel::kInfo, "lockout",
       {{"origin", std::string(origin)},
        {"active", active},
        {"reason", std::string(safety::to_string(inputs_.lockout.reason))},
        {"seq", static_cast<std::int64_t>(local_lockout_seq_)}});
  return {true,
          {},
          "lockout seq " + std::to_string(local_lockout_seq_) + " applies from the next step"};
}

CommandResult SeatAgent::set_lockout_unknown(std::string_view why, std::string_view origin) {
  inputs_.lockout.known = false;
  emit(status_.t_ms, EventLevel::kWarn, "lockout",
       {{"origin", std::string(origin)}, {"known", false}, {"cause", std::string(why)}});
  return {true, {}, "lockout unknown: the seat is held locked"};
}

CommandResult SeatAgent::set_mode(ControlMode mode, std::optional<int> manual_level,
                                  std::string_view origin) {
  if (manual_level && (*manual_level < 0 || *manual_level > config_.controller.manual_levels)) {
    return CommandResult::failure("level " + std::to_string(*manual_level) + " is outside 0.." +
                                  std::to_string(config_.controller.manual_levels));
  }
  controller_.set_mode(mode);
  status_.mode = mode;
  if (manual_level) {
    controller_.set_manual_level(*manual_level);
    status_.manual_level = *manual_level;
  }
  std::vector<std::pair<std::string, FieldValue>> fields{{"origin", std::string(origin)},
                                                         {"mode", std::string(to_string(mode))}};
  if (manual_level) fields.emplace_back("manual_level", static_cast<std::int64_t>(*manual_level));
  emit(status_.t_ms, EventLevel::kInfo, "mode", std::move(fields));
  CommandResult result;
  if (!supervisor_.last().adjustments_allowed) {
    result.note = "held: safety state " + std::string(safety::to_string(supervisor_.last().state)) +
                  " allows no adjustment; the mode applies once it does";
  }
  return result;
}

CommandResult SeatAgent::set_manual_level(int level, std::string_view origin) {
  return set_mode(ControlMode::kManual, level, origin);
}

CommandResult SeatAgent::set_preference(const PassengerPreference& preference,
                                        std::string_view origin) {
  controller_.set_preference(preference);
  emit(status_.t_ms, EventLevel::kInfo, "preference",
       {{"origin", std::string(origin)},
        {"ideal", std::string(preference.ideal == IdealModel::kZenk ? "zenk" : "mergl")},
        {"lumbar_preference", preference.lumbar_preference}});
  return {};
}

CommandResult SeatAgent::emergency_stop(std::string_view origin) {
  emergency_pulse_ = true;
  emit(status_.t_ms, EventLevel::kWarn, "command",
       {{"origin", std::string(origin)}, {"command", std::string("estop")}});
  return {true, {}, "emergency stop: vent, latched until reset"};
}

CommandResult SeatAgent::reset(std::string_view origin) {
  reset_pulse_ = true;
  emit(status_.t_ms, EventLevel::kInfo, "command",
       {{"origin", std::string(origin)}, {"command", std::string("reset")}});
  return {true, {}, "reset requested: latched faults whose cause has gone clear in the next step"};
}

std::vector<std::uint8_t> SeatAgent::begin_stop(std::int64_t t_ms) {
  if (stopping_) return {};
  if (procedure_) end_maintenance(t_ms, std::string("the agent is stopping"));
  stopping_ = true;
  emit(t_ms, EventLevel::kInfo, "stop",
       {{"link", std::string(to_string(status_.link))},
        {"cause", std::string("stop requested: valves closed, compressor off")}});
  if (config_.protocol == fb::Protocol::kThesis || status_.link == AgentLinkState::kDisconnected) {
    return {};
  }
  return command_bytes();
}

AgentStatus SeatAgent::status() const {
  AgentStatus s = status_;
  const safety::SafetyDecision& d = supervisor_.last();
  s.stopping = stopping_;
  s.last_frame_age_ms =
      last_frame_ms_ ? std::optional<std::int64_t>(status_.t_ms - *last_frame_ms_) : std::nullopt;
  s.safety_state = d.state;
  s.faults = d.faults;
  s.adjustments_allowed = d.adjustments_allowed;
  s.lockout = inputs_.lockout;
  s.acked_lockout_seq = d.acked_lockout_seq;
  s.lockout_compliant = d.lockout_compliant;
  s.cabin_kpa = inputs_.cabin_pressure_kpa;
  s.gauge_kpa = inputs_.air_spring_gauge_kpa;
  s.supply_volts = inputs_.supply_volts;
  s.controller = controller_.status();
  s.has_contact = metrics_.has_contact;
  s.brd_percent = metrics_.brd_percent;
  s.peak_kpa = metrics_.peak_kpa;
  s.peak_sensor_id = metrics_.peak_sensor_id;
  s.contact_area_m2 = metrics_.contact_area_m2;
  s.total_force_n = metrics_.total_force_n;
  s.region_share = metrics_.region_share;
  s.excluded_count = metrics_.excluded_count;
  s.saturated_count = metrics_.saturated_count;
  s.calibration = calibration_status_;
  s.maintenance.running = procedure_ != nullptr;
  if (procedure_) {
    s.maintenance.request = procedure_->request();
    s.maintenance.waiting_for_rig = pending_rig_request().has_value();
    s.maintenance.planned_ms = procedure_->planned_ms();
  }
  return s;
}

CommandResult SeatAgent::start_maintenance(MaintenanceKind kind, std::int64_t t_ms,
                                           std::string_view origin) {
  const std::string name = to_string(kind);
  const auto refuse = [&](const std::string& why) {
    emit(t_ms, EventLevel::kWarn, "maintenance",
         {{"action", std::string("refused")},
          {"kind", name},
          {"origin", std::string(origin)},
          {"cause", why}});
    return CommandResult::failure(name + " not started: " + why);
  };
  const safety::SafetyDecision& d = supervisor_.last();
  if (procedure_) {
    return refuse(std::string("a ") + to_string(status_.maintenance.kind) +
                  " is running (started by " + status_.maintenance.origin + ")");
  }
  if (stopping_) return refuse("the agent is stopping");
  if (needs_rig(kind) && config_.maintenance.rig_device.empty()) {
    return refuse(
        "no rig configured (maintenance.rig_device); only the zero check runs without "
        "the technician's rig");
  }
  if (!inputs_.lockout.known) return refuse("the lockout is unknown (the seat is held locked)");
  if (inputs_.lockout.active) {
    return refuse("the lockout is on (" + std::string(safety::to_string(inputs_.lockout.reason)) +
                  "); maintenance waits until it ends");
  }
  if ((d.faults & safety::kLatchedFaults) != 0) {
    return refuse("latched fault(s) " + safety::fault_names(d.faults & safety::kLatchedFaults) +
                  ": reset first");
  }
  if (status_.link != AgentLinkState::kConnected || !stepped_) {
    return refuse("the board link is " + std::string(to_string(status_.link)) +
                  ": no frames to measure");
  }
  if (d.state != safety::SafetyState::kNormal) {
    return refuse("the safety state is " + std::string(safety::to_string(d.state)) +
                  (d.faults != 0 ? " (" + safety::fault_names(d.faults) + ")" : std::string()) +
                  "; it must be normal");
  }
  if (metrics_.has_contact) {
    return refuse("the seat is occupied (contact on the mat); maintenance needs an empty seat");
  }
  const MaintenanceConfig& m = config_.maintenance;
  const std::size_t n = config_.mat.sensor_count();
  try {
    normalization_ = nullptr;
    recalibration_ = nullptr;
    switch (kind) {
      case MaintenanceKind::kZeroCheck:
        procedure_ = std::make_unique<ZeroCheckProcedure>(n, m.zero_check);
        break;
      case MaintenanceKind::kPreconditioning:
        procedure_ = std::make_unique<PreconditioningProcedure>(n, m.preconditioning);
        break;
      case MaintenanceKind::kNormalization: {
        NormalizationOptions o = m.normalization;
        o.id = "normalized seat " + config_.seat_id;
        auto p = std::make_unique<NormalizationProcedure>(pipeline_.calibration(), o);
        normalization_ = p.get();
        procedure_ = std::move(p);
        break;
      }
      case MaintenanceKind::kRecalibration: {
        RecalibrationOptions o = m.recalibration;
        o.id = "recalibrated seat " + config_.seat_id;
        auto p = std::make_unique<RecalibrationProcedure>(
            pipeline_.calibration(), RecalibrationProcedure::reference_sensors(config_.mat), o);
        recalibration_ = p.get();
        procedure_ = std::move(p);
        break;
      }
    }
  } catch (const std::exception& error) {
    procedure_.reset();
    normalization_ = nullptr;
    recalibration_ = nullptr;
    return refuse(error.what());
  }
  status_.maintenance.kind = kind;
  status_.maintenance.origin = std::string(origin);
  status_.maintenance.started_ms = t_ms;
  rig_confirmed_.reset();
  if (!needs_rig(kind)) {
    // Nothing presses on an empty seat: no rig to wait for, contact counts at once.
    rig_confirmed_ = RigRequest{};
    rig_confirmed_ms_ = t_ms - kContactCheckAfterReleaseMs;
  }
  const double planned = procedure_->planned_ms();
  emit(t_ms, EventLevel::kInfo, "maintenance",
       {{"action", std::string("start")},
        {"kind", name},
        {"origin", std::string(origin)},
        {"planned_ms", planned}});
  char note[96];
  std::snprintf(note, sizeof note, "%s started: about %.0f ms of measuring%s", name.c_str(),
                planned, needs_rig(kind) ? " plus the rig's moves" : "");
  return {true, {}, note};
}

CommandResult SeatAgent::restore_calibration(const StoredCalibration& stored, std::int64_t t_ms) {
  const auto refuse = [&](const std::string& why) {
    emit(t_ms, EventLevel::kWarn, "calibration",
         {{"action", std::string("refused")},
          {"source", std::string("hub")},
          {"set_id", stored.set_id},
          {"hub_version", static_cast<std::int64_t>(stored.version)},
          {"kept", calibration_status_.id},
          {"cause", why}});
    return CommandResult::failure("calibration set " + stored.set_id + " from the hub refused: " +
                                  why + "; the seat keeps '" + calibration_status_.id + "'");
  };
  if (!wants_hub_calibration()) {
    return refuse("the seat has its own calibration (" +
                  std::string(to_string(calibration_status_.source)) +
                  "), which a hub copy never replaces");
  }
  if (procedure_) {
    return refuse("a " + std::string(to_string(status_.maintenance.kind)) +
                  " is running; its result becomes the seat's calibration");
  }
  if (stopping_) return refuse("the agent is stopping");
  CalibrationSet set;
  try {
    set = CalibrationSet::from_json_text(stored.json_text, "hub set " + stored.set_id);
    set.validate("hub set " + stored.set_id, &config_.mat);
    if (set.mat_name != config_.mat.name) {
      throw CalibrationError("it belongs to mat '" + set.mat_name + "', this seat has mat '" +
                             config_.mat.name + "'");
    }
    // A set measured on another unit describes another mat, however alike the two are.
    if (!set.unit_serial.empty() && !config_.unit_serial.empty() &&
        set.unit_serial != config_.unit_serial) {
      throw CalibrationError("it was measured on unit " + set.unit_serial + ", this seat is unit " +
                             config_.unit_serial);
    }
    pipeline_ = PressurePipeline(config_.mat, set, config_.sensing);
  } catch (const std::exception& error) {
    return refuse(error.what());
  }
  controller_.restart();  // its search was on the factory default's pressures
  calibration_status_ = CalibrationStatus{CalibrationSource::kHub, set.id, stored.set_id,
                                          stored.version, stored.created_ms};
  calibration_missing_ = false;
  emit(t_ms, EventLevel::kInfo, "calibration",
       {{"action", std::string("restored")},
        {"source", std::string("hub")},
        {"id", set.id},
        {"set_id", stored.set_id},
        {"hub_version", static_cast<std::int64_t>(stored.version)},
        {"created_ms", stored.created_ms}});
  return {true,
          {},
          "calibration set " + stored.set_id + " (hub version " + std::to_string(stored.version) +
              ", '" + set.id + "') in use from the next frame"};
}

CommandResult SeatAgent::abort_maintenance(std::string_view why, std::int64_t t_ms) {
  if (!procedure_) return CommandResult::failure("no maintenance procedure is running");
  end_maintenance(t_ms, std::string(why));
  return {};
}

std::optional<RigRequest> SeatAgent::pending_rig_request() const {
  if (!procedure_ || !needs_rig(status_.maintenance.kind)) return std::nullopt;
  const RigRequest wanted = procedure_->request();
  if (rig_confirmed_ && *rig_confirmed_ == wanted) return std::nullopt;
  return wanted;
}

void SeatAgent::rig_applied(const RigRequest& request, std::int64_t t_ms) {
  if (!procedure_ || procedure_->request() != request) return;
  rig_confirmed_ = request;
  rig_confirmed_ms_ = t_ms;
  emit(t_ms, EventLevel::kDebug, "maintenance",
       {{"action", std::string("rig")}, {"load", rig_text(request)}});
}

std::optional<MaintenanceOutcome> SeatAgent::take_maintenance_outcome() {
  std::optional<MaintenanceOutcome> out = std::move(outcome_);
  outcome_.reset();
  return out;
}

void SeatAgent::check_maintenance(std::int64_t t_ms, const fb::BoardFrame* frame,
                                  const safety::SafetyDecision& decision) {
  if (!procedure_) return;
  if (!inputs_.lockout.known) {
    end_maintenance(t_ms, std::string("the lockout became unknown (the seat is held locked)"));
  } else if (inputs_.lockout.active) {
    end_maintenance(t_ms,
                    "lockout on (" + std::string(safety::to_string(inputs_.lockout.reason)) + ")");
  } else if (const std::uint32_t faults = decision.faults & ~safety::kReportedOnlyFaults;
             decision.state != safety::SafetyState::kNormal || faults != 0) {
    end_maintenance(
        t_ms, "safety state " + std::string(safety::to_string(decision.state)) +
                  (faults != 0 ? " with fault(s) " + safety::fault_names(faults) : std::string()));
  } else if (frame != nullptr) {
    const RigRequest wanted = procedure_->request();
    const bool confirmed = rig_confirmed_ && *rig_confirmed_ == wanted;
    if (confirmed && wanted.mode == RigRequest::Mode::kNone && metrics_.has_contact &&
        t_ms - rig_confirmed_ms_ >= kContactCheckAfterReleaseMs) {
      end_maintenance(t_ms, std::string("contact on the mat while nothing should press on it: "
                                        "someone sat down"));
      return;
    }
    if (!confirmed) return;  // the rig is still moving: these readings are not the load's
    procedure_->feed(*frame, static_cast<double>(t_ms));
    if (procedure_->done()) end_maintenance(t_ms, std::nullopt);
  }
}

void SeatAgent::end_maintenance(std::int64_t t_ms, const std::optional<std::string>& aborted) {
  MaintenanceOutcome out;
  out.origin = status_.maintenance.origin;
  out.record = procedure_->record();
  MaintenanceRecord& r = out.record;
  r.kind = status_.maintenance.kind;
  r.started_ms = static_cast<double>(status_.maintenance.started_ms);
  r.finished_ms = static_cast<double>(t_ms);
  if (aborted) {
    r.passed = false;
    r.sensors.clear();
    r.summary = std::string(to_string(r.kind)) + " aborted: " + *aborted;
    const RigRequest at = procedure_->request();
    r.details_json = nlohmann::json{{"aborted", *aborted}, {"rig_request", rig_text(at)}}.dump(
        -1, ' ', false, nlohmann::json::error_handler_t::replace);
  } else if (r.passed && (normalization_ != nullptr || recalibration_ != nullptr)) {
    const CalibrationSet& fitted =
        normalization_ != nullptr ? normalization_->calibration() : recalibration_->calibration();
    try {
      pipeline_ = PressurePipeline(config_.mat, fitted, config_.sensing);
      out.calibration = fitted;
      out.calibration->unit_serial = config_.unit_serial;  // measured on this unit
      calibration_status_ =
          CalibrationStatus{CalibrationSource::kMaintenance, fitted.id, {}, {}, {}};
      calibration_missing_ = false;
      calibration_failed_ = false;
    } catch (const std::exception& error) {
      r.passed = false;
      r.summary += std::string("; the new calibration was not applied: ") + error.what();
    }
  }
  // A calibration that ran to its end and failed leaves the mat uncalibrated as far as anyone
  // knows (the old set may be why it failed); an aborted one says nothing about the mat.
  if (!aborted && !r.passed && (normalization_ != nullptr || recalibration_ != nullptr)) {
    calibration_failed_ = true;
  }
  procedure_.reset();
  normalization_ = nullptr;
  recalibration_ = nullptr;
  rig_confirmed_.reset();
  controller_.restart();  // it was idle: search afresh
  MaintenanceStatus& m = status_.maintenance;
  ++m.records;
  m.last_kind = r.kind;
  m.last_passed = r.passed;
  m.last_summary = r.summary;
  emit(t_ms, r.passed ? EventLevel::kInfo : EventLevel::kWarn, "maintenance",
       {{"action", std::string(aborted ? "aborted" : "finished")},
        {"kind", std::string(to_string(r.kind))},
        {"origin", out.origin},
        {"passed", r.passed},
        {"duration_ms", r.duration_ms()},
        {"calibration", std::string(out.calibration ? out.calibration->id : "")},
        {"summary", r.summary}});
  outcome_ = std::move(out);
}

}  // namespace seat_agent
