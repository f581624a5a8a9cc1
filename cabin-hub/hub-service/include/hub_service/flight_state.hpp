// The hub's flight state: what every seat was last told about the phase and the lockout, kept in
// a small file of its own beside the database so a restarted hub goes on from exactly that, even
// when the audit log (written behind publishing) lags. Text in, text out: the process reads and
// writes the file (cabin_hub::HubRuntime), synced before the CabinState that carries a change is
// published.
//
//   cabin_hub::FlightState state = hub.flight_state();
//   std::string text = cabin_hub::flight_state_json(state);
//   cabin_hub::FlightStateRead read = cabin_hub::parse_flight_state(text);
//   if (!read.state) log("flight_state_damaged", read.error);
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "hub_core/types.hpp"

namespace cabin_hub {

struct FlightState {
  FlightPhase phase = FlightPhase::kBoarding;
  LockoutReason crew = LockoutReason::kNone;  // the crew's demand: none, turbulence, ...
  std::uint32_t lockout_seq = 0;
  // The effective lockout the seats were told (the phase's or the crew's): for people reading
  // the file; the phase and the crew demand alone decide it on restore.
  bool lockout_active = false;
  LockoutReason lockout_reason = LockoutReason::kNone;
  bool operator==(const FlightState&) const = default;
};

// One JSON object on one line: {"format":1,"phase":"cruise","crew_lockout":"turbulence",...}.
std::string flight_state_json(const FlightState& state);

// Errors are values: a state, or the reason the text is not one ("phase: unknown 'x'").
struct FlightStateRead {
  std::optional<FlightState> state;
  std::string error;  // empty when state is set
};
FlightStateRead parse_flight_state(std::string_view text);

// What the process found at start, for Hub::start.
struct FlightRestore {
  std::optional<FlightState> saved;  // the state file: wins over the audit log
  // A state file that exists but cannot be read: the audit log, with a crew lockout on top,
  // since the seats may have been locked out.
  bool saved_damaged = false;
};

}  // namespace cabin_hub
