#include "seat_agent/agent.hpp"

#include <algorithm>
#include <cmath>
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

safety::SafetyConfig safety_config(const AgentConfig& config) {
  safety::SafetyConfig s = config.safety;
  s.stale_after_ms = config.stale_after_ms;
  return s;
}

CalibrationSet calibration_of(const AgentConfig& config) {
  return config.calibration ? *config.calibration : CalibrationSet::from_mat(config.mat);
}

EventLevel level_of(const safety::SafetyEvent& event) {
  const bool calm =
      event.to == safety::SafetyState::kNormal || event.to == safety::SafetyState::kLockout;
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
      controller_(config.controller),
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

  const safety::ActuatorCommand request = controller_.update(
      static_cast<double>(t_ms), frame != nullptr ? &metrics_ : nullptr, pneumatics_);
  inputs_.now_ms = t_ms;
  inputs_.last_sent_command_seq = last_sent_seq_;
  inputs_.emergency_stop = emergency_pulse_;
  inputs_.reset_requested = reset_pulse_;
  const safety::SafetyDecision& decision = supervisor_.update(inputs_, request);
  emergency_pulse_ = false;  // the supervisor latches it
  reset_pulse_ = false;
  log_decision(decision);
  if (decision.adjustments_allowed && !was_allowed_) controller_.restart();
  was_allowed_ = decision.adjustments_allowed;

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
    if ((command.valves & safety::kVentBoth) != 0) {
      thesis = fb::thesis::ValveCommand::kDeflate;
    } else if (command.compressor_volts > 0) {
      thesis = fb::thesis::ValveCommand::kInflate;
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
  return s;
}

}  // namespace seat_agent
