// The control protocol (docs/cabin-hub.md): a request checked by parse_control_request
// (hub_control_request.cpp), then handed to the Hub's requests.
#include <variant>

#include "hub_service/control_request.hpp"
#include "hub_service/hub_service.hpp"

namespace cabin_hub {

Reply Hub::handle_request(const nlohmann::json& request, TimeMs now_ms,
                          const nlohmann::json& caller) {
  caller_ = caller;
  Reply reply = dispatch_request(request, now_ms);
  caller_ = nullptr;
  return reply;
}

Reply Hub::dispatch_request(const nlohmann::json& request, TimeMs now_ms) {
  std::variant<ControlRequest, Reply> parsed = parse_control_request(request);
  if (Reply* bad = std::get_if<Reply>(&parsed)) return std::move(*bad);
  const ControlRequest& r = std::get<ControlRequest>(parsed);
  switch (r.command) {
    case ControlCommand::kStatus: {
      Reply reply;
      reply.result = status(now_ms);
      return reply;
    }
    case ControlCommand::kPhase:
      return request_phase(r.phase, r.actor, now_ms);
    case ControlCommand::kLockout:
      return request_lockout(r.on, r.reason, r.actor, now_ms);
    case ControlCommand::kAssign:
      return assign_passenger(r.seat, r.passenger, r.model, r.lumbar, r.actor, now_ms);
    case ControlCommand::kClear:
      return clear_passenger(r.seat, r.actor, now_ms);
    case ControlCommand::kReset:
      return reset_faults(r.seat, r.actor, now_ms);
    case ControlCommand::kMaintain:
      return start_maintenance(r.seat, r.kind, r.actor, now_ms);
    case ControlCommand::kResetDepressurization:
      return reset_depressurization(r.actor, now_ms);
    case ControlCommand::kErase:
      return erase_passenger(r.passenger, r.actor, now_ms);
    case ControlCommand::kManifest:
      return take_manifest(r.passengers, r.actor, now_ms);
    case ControlCommand::kLoadProfiles:
      return load_profiles(r.profiles, r.actor, now_ms);
    case ControlCommand::kImportCalibration:
      return import_calibration(r.set, r.actor, now_ms);
  }
  return {};
}

}  // namespace cabin_hub
