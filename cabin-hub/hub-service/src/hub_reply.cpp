// What a hub call gives back (hub_service/reply.hpp).
#include <utility>

#include "hub_service/reply.hpp"

namespace cabin_hub {

void HubOutput::append(HubOutput&& other) {
  for (auto& s : other.states) states.push_back(std::move(s));
  for (auto& c : other.commands) commands.push_back(std::move(c));
  for (auto& a : other.acks) acks.push_back(std::move(a));
  for (auto& a : other.calibration_acks) calibration_acks.push_back(std::move(a));
  for (auto& r : other.calibration_restores) calibration_restores.push_back(std::move(r));
}

std::string_view to_string(RequestError error) {
  switch (error) {
    case RequestError::kNone:
      return "ok";
    case RequestError::kBadRequest:
      return "bad_request";
    case RequestError::kUnknownSeat:
      return "unknown_seat";
    case RequestError::kRefused:
      return "refused";
    case RequestError::kStorage:
      return "storage";
  }
  return "internal";
}

}  // namespace cabin_hub
