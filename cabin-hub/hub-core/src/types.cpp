#include "hub_core/types.hpp"

#include <array>

namespace cabin_hub {
namespace {

constexpr std::array<std::string_view, kFlightPhaseCount> kPhaseNames = {
    "boarding", "taxi_out", "takeoff", "climb",   "cruise",
    "descent",  "approach", "landing", "taxi_in", "deboarding"};
constexpr std::array<std::string_view, 7> kReasonNames = {
    "none", "taxi", "takeoff", "landing", "turbulence", "emergency", "crew"};

}  // namespace

std::string_view to_string(FlightPhase phase) {
  return kPhaseNames.at(static_cast<std::size_t>(phase));
}

std::optional<FlightPhase> parse_flight_phase(std::string_view text) {
  for (std::size_t i = 0; i < kPhaseNames.size(); ++i) {
    if (kPhaseNames[i] == text) return static_cast<FlightPhase>(i);
  }
  return std::nullopt;
}

std::string_view to_string(LockoutReason reason) {
  return kReasonNames.at(static_cast<std::size_t>(reason));
}

std::optional<LockoutReason> parse_lockout_reason(std::string_view text) {
  for (std::size_t i = 0; i < kReasonNames.size(); ++i) {
    if (kReasonNames[i] == text) return static_cast<LockoutReason>(i);
  }
  return std::nullopt;
}

}  // namespace cabin_hub
