// What a hub call gives back: the samples to send and, for a request, whether it was done and
// why not. Apart from the Hub (hub_service.hpp) so the control requests can be checked without
// it (control_request.hpp).
//
//   cabin_hub::Reply r = hub.request_lockout(true, "turbulence", "crew", now_ms);
//   if (!r.ok()) print(to_string(r.error), r.message); else publish(r.output);
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

#include "cabinPubSubTypes.h"

namespace cabin_hub {

// What the hub wants sent, in this order.
struct HubOutput {
  std::vector<cabin::CabinState> states;  // to broadcast on cabin_state (at most one)
  std::vector<cabin::SeatCommand> commands;
  std::vector<cabin::MaintenanceAck> acks;
  std::vector<cabin::CalibrationAck> calibration_acks;
  std::vector<cabin::CalibrationRestore> calibration_restores;
  void append(HubOutput&& other);
  bool empty() const {
    return states.empty() && commands.empty() && acks.empty() && calibration_acks.empty() &&
           calibration_restores.empty();
  }
};

enum class RequestError : std::uint8_t {
  kNone,
  kBadRequest,   // malformed request, unknown phase/reason/kind name, bad passenger id
  kUnknownSeat,  // never seen (no status or record, now or before)
  kRefused,      // a valid request the hub will not do now (illegal transition, lockout active)
  kStorage,      // the database failed (not busy: busy writes are queued)
};
std::string_view to_string(RequestError error);  // "bad_request", "unknown_seat", ...

struct Reply {
  RequestError error = RequestError::kNone;
  std::string message{};  // why not, when not ok
  nlohmann::json result = nlohmann::json::object();
  HubOutput output{};
  bool ok() const { return error == RequestError::kNone; }
};

}  // namespace cabin_hub
