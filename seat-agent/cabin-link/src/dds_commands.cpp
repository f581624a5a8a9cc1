#include "dds_commands.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>

#include "dds_idl.hpp"
#include "proto/samples.hpp"

namespace seat_agent::dds_link {
namespace {

constexpr std::size_t kRememberedCommands = 64;

AgentRequest request_of(AgentRequest::Kind kind) {
  AgentRequest r;
  r.kind = kind;
  return r;
}

// The learned set-points a profile brings, as the status reports them.
std::optional<std::array<float, 2>> learned_of(const cabin::PassengerProfile& p) {
  if (!p.has_learned()) return std::nullopt;
  return std::array<float, 2>{p.learned_air_spring_kpa()[0], p.learned_air_spring_kpa()[1]};
}

// A manual mode's air-spring pressures as the agent's level: both springs move together, so the
// higher of the two, as a share of the highest set-point.
int manual_level(const cabin::SeatCommand& c, const CommandDispatch::Options& options) {
  const double kpa = std::max(c.manual_air_spring_kpa()[0], c.manual_air_spring_kpa()[1]);
  return static_cast<int>(
      std::lround(std::clamp(kpa / options.max_setpoint_kpa, 0.0, 1.0) * options.manual_levels));
}

}  // namespace

CommandDispatch::CommandDispatch(Options options, Passenger& passenger,
                                 Write<cabin::CommandResult> write, Log log)
    : options_(std::move(options)),
      passenger_(passenger),
      write_(std::move(write)),
      log_(std::move(log)) {}

void CommandDispatch::on_command(AgentPort& agent, const cabin::SeatCommand& c) {
  if (seen_before(c.command_id().to_string())) return;
  if (c.valid_until_ms() <= 0) {
    answer(c, false, "refused: no expiry (valid_until_ms must be set)");
    return;
  }
  if (proto::wall_clock_ms() > c.valid_until_ms()) {
    answer(c, false, "expired: valid until " + std::to_string(c.valid_until_ms()) + " ms");
    return;
  }
  run(agent, c);
}

bool CommandDispatch::seen_before(const std::string& command_id) {
  if (std::find(seen_.begin(), seen_.end(), command_id) != seen_.end()) return true;
  seen_.push_back(command_id);
  if (seen_.size() > kRememberedCommands) seen_.pop_front();
  return false;
}

void CommandDispatch::run(AgentPort& agent, const cabin::SeatCommand& c) {
  switch (c.kind()) {
    case cabin::CMD_ASSIGN_PASSENGER:
      return assign_passenger(agent, c);
    case cabin::CMD_CLEAR_PASSENGER:
      return clear_passenger(agent, c);
    case cabin::CMD_SET_MODE:
      return set_mode(agent, c);
    case cabin::CMD_RESET_FAULT:
      return request(agent, c, request_of(AgentRequest::Kind::kReset));
    case cabin::CMD_START_MAINTENANCE:
      return start_maintenance(agent, c);
  }
}

void CommandDispatch::assign_passenger(AgentPort& agent, const cabin::SeatCommand& c) {
  const cabin::PassengerProfile& p = c.profile();
  AgentRequest r = request_of(AgentRequest::Kind::kPreference);
  r.preference = preference_of(p);
  const AgentReply reply = agent.handle(r, "hub");
  if (!reply.result.ok) return answer(c, false, reply.result.error);
  passenger_.assign(p.passenger_id().to_string(), learned_of(p));
  answer(c, true, "passenger " + passenger_.id + (p.has_learned() ? " (learned settings)" : ""));
}

void CommandDispatch::clear_passenger(AgentPort& agent, const cabin::SeatCommand& c) {
  // The default preference: no learned start.
  const AgentReply reply = agent.handle(request_of(AgentRequest::Kind::kPreference), "hub");
  if (reply.result.ok) passenger_.clear();
  answer(c, reply.result.ok, reply.result.ok ? "" : reply.result.error);
}

void CommandDispatch::set_mode(AgentPort& agent, const cabin::SeatCommand& c) {
  AgentRequest r = request_of(AgentRequest::Kind::kMode);
  if (c.mode() == cabin::MODE_OFF) {
    r.mode = ControlMode::kOff;
  } else if (c.mode() == cabin::MODE_AUTO) {
    r.mode = ControlMode::kAuto;
  } else if (c.mode() == cabin::MODE_MANUAL) {
    r.mode = ControlMode::kManual;
    r.level = manual_level(c, options_);
  } else {
    return answer(c, false, "mode must be off, auto or manual");
  }
  const AgentReply reply = agent.handle(r, "hub");
  std::string message = reply.result.ok ? reply.result.note : reply.result.error;
  if (reply.result.ok && r.level) {
    message = "manual level " + std::to_string(*r.level) + " of " +
              std::to_string(options_.manual_levels) + " (both air-springs together)" +
              (message.empty() ? "" : "; " + message);
  }
  answer(c, reply.result.ok, message);
}

void CommandDispatch::start_maintenance(AgentPort& agent, const cabin::SeatCommand& c) {
  const std::optional<MaintenanceKind> kind = from_idl(c.maintenance());
  if (!kind) {
    return answer(c, false,
                  "'" + maintenance_name(c.maintenance()) + "' is a record kind, not a procedure");
  }
  AgentRequest r = request_of(AgentRequest::Kind::kMaintain);
  r.maintenance = *kind;
  request(agent, c, r);
}

void CommandDispatch::request(AgentPort& agent, const cabin::SeatCommand& c,
                              const AgentRequest& r) {
  const AgentReply reply = agent.handle(r, "hub");
  answer(c, reply.result.ok, reply.result.ok ? reply.result.note : reply.result.error);
}

void CommandDispatch::answer(const cabin::SeatCommand& c, bool ok, const std::string& message) {
  cabin::CommandResult r;
  r.seat_id(options_.seat_id);
  r.command_id(c.command_id());
  r.kind(c.kind());
  r.ok(ok);
  r.message(bounded(message, cabin::MESSAGE_MAX));
  r.agent_time_ms(proto::wall_clock_ms());
  write_(r);
  log_(ok ? EventLevel::kInfo : EventLevel::kWarn, "cabin",
       "command " + c.command_id().to_string() + (ok ? " done" : " refused") +
           (message.empty() ? std::string() : ": " + message));
}

}  // namespace seat_agent::dds_link
