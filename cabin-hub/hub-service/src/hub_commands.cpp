// Commands to seats: making and sending a SeatCommand (audited, remembered until its result),
// maintenance and fault resets on request, and the seats' CommandResults.
#include <utility>

#include "hub_service/hub_service.hpp"
#include "internal/names.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;
using detail::command_name;
using detail::failure;
using detail::fault_names;

}  // namespace

// Command ids carry the hub's boot time, so a restarted hub never reuses one.
cabin::SeatCommand Hub::new_command(const std::string& seat_id, cabin::CommandKind kind,
                                    TimeMs now_ms) {
  cabin::SeatCommand c;
  c.seat_id(seat_id);
  c.command_id("hub-" + std::to_string(boot_ms_) + "-" + std::to_string(++command_counter_));
  c.kind(kind);
  c.mode(cabin::MODE_OFF);
  c.maintenance(cabin::MAINT_ZERO_CHECK);
  c.issued_ms(now_ms);
  c.valid_until_ms(now_ms + config_.command_valid_ms);
  // An unused profile must still validate on the seat's side.
  cabin::PassengerProfile none;
  none.passenger_id("-");
  c.profile(none);
  return c;
}

void Hub::send(cabin::SeatCommand command, std::string_view actor, TimeMs now_ms, Reply& reply) {
  if (std::string why = proto::validate(command); !why.empty()) {
    reply.error = RequestError::kBadRequest;
    reply.message = why;
    return;
  }
  const std::string seat_id = command.seat_id().to_string();
  const std::string command_id = command.command_id().to_string();
  SeatEntry& seat = seats_[seat_id];
  seat.last_command = CommandInfo{command_id, command.kind(), now_ms, std::nullopt, {}};
  open_commands_[command_id] = {seat_id, command.kind()};
  json detail = {{"command_id", command_id}, {"kind", command_name(command.kind())}};
  if (command.kind() == cabin::CMD_START_MAINTENANCE) {
    detail["procedure"] = storage::to_string(detail::to_storage(command.maintenance()));
  }
  if (command.kind() == cabin::CMD_RESET_FAULT)
    detail["faults"] = fault_names(command.fault_mask());
  audit(now_ms, actor, storage::audit_kind::kCommand, seat_id, detail);
  log(Level::kInfo, "command_sent",
      {{"seat", seat_id}, {"command_id", command_id}, {"kind", command_name(command.kind())}});
  reply.result["command_id"] = command_id;
  if (!seat.last || now_ms - seat.last_ms > config_.compliance.silent_after_ms) {
    reply.result["warning"] = "seat " + seat_id +
                              " is silent: it gets the command only if it "
                              "is up within " +
                              std::to_string(config_.command_valid_ms / 1000) + " s";
  }
  reply.output.commands.push_back(std::move(command));
}

Reply Hub::start_maintenance(std::string_view seat_id, std::string_view kind,
                             std::string_view actor, TimeMs now_ms) {
  if (auto bad = check_seat(seat_id)) return std::move(*bad);
  const std::optional<cabin::MaintenanceKind> procedure = detail::parse_procedure(kind);
  if (!procedure) {
    return failure(RequestError::kBadRequest, "unknown procedure '" + std::string(kind) +
                                                  "' (recalibrate, normalize, precondition, zero)");
  }
  if (fsm_.lockout().active) {
    return failure(RequestError::kRefused, "the cabin is locked out (" +
                                               std::string(to_string(fsm_.lockout().reason)) +
                                               "): maintenance waits until the lockout ends");
  }
  cabin::SeatCommand command =
      new_command(std::string(seat_id), cabin::CMD_START_MAINTENANCE, now_ms);
  command.maintenance(*procedure);
  Reply reply;
  send(std::move(command), actor, now_ms, reply);
  reply.result["seat"] = seat_id;
  reply.result["procedure"] = storage::to_string(detail::to_storage(*procedure));
  flush(now_ms, reply.output, false);
  return reply;
}

// Resets what the seat last reported, active and latched: the crew cannot name other faults.
Reply Hub::reset_faults(std::string_view seat_id, std::string_view actor, TimeMs now_ms) {
  if (auto bad = check_seat(seat_id)) return std::move(*bad);
  auto it = seats_.find(seat_id);
  const std::uint32_t mask = it != seats_.end() && it->second.last
                                 ? it->second.last->latched_faults() | it->second.last->faults()
                                 : 0U;
  if (mask == 0) {
    return failure(RequestError::kRefused,
                   "seat " + std::string(seat_id) + " reports no faults to reset");
  }
  cabin::SeatCommand command = new_command(std::string(seat_id), cabin::CMD_RESET_FAULT, now_ms);
  command.fault_mask(mask);
  Reply reply;
  send(std::move(command), actor, now_ms, reply);
  reply.result["seat"] = seat_id;
  reply.result["faults"] = fault_names(mask);
  flush(now_ms, reply.output, false);
  return reply;
}

HubOutput Hub::on_command_result(const cabin::CommandResult& result, TimeMs now_ms) {
  HubOutput out;
  ++counters_.results;
  if (std::string why = proto::validate(result); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  const std::string command_id = result.command_id().to_string();
  auto it = open_commands_.find(command_id);
  if (it == open_commands_.end()) {  // sent before a restart, or answered already
    ++counters_.unknown_results;
    log(Level::kDebug, "command_result_unknown",
        {{"seat", result.seat_id().to_string()}, {"command_id", command_id}});
    return out;
  }
  const std::string seat_id = result.seat_id().to_string();
  const auto [sent_to, kind] = it->second;
  if (sent_to != seat_id) {
    reject("CommandResult " + command_id + ": from seat " + seat_id + ", but the command went to " +
               sent_to,
           now_ms);
    return out;
  }
  SeatEntry& seat = seats_[seat_id];
  if (seat.last_command && seat.last_command->command_id == command_id) {
    seat.last_command->ok = result.ok();
    seat.last_command->message = result.message().to_string();
  }
  const json fields = {{"command_id", command_id},
                       {"kind", command_name(kind)},
                       {"ok", result.ok()},
                       {"message", result.message().to_string()}};
  json logged = fields;
  logged["seat"] = seat_id;
  log(result.ok() ? Level::kInfo : Level::kWarn, "command_result", logged);
  audit(now_ms, "seat:" + seat_id, storage::audit_kind::kCommand, seat_id, fields);
  open_commands_.erase(it);
  flush(now_ms, out, false);
  return out;
}

}  // namespace cabin_hub
