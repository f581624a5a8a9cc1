// Where a lockout acknowledgement's time goes. Each seat agent logs, per lockout change it applies,
// the time from the hub's write to the sample's arrival (hub_to_seat_ms) and from its arrival to
// the acknowledging status written (in_seat_ms); the hub measures the whole, from its change to
// the status's arrival. The rest is the way back (seat_to_hub_ms). Pure.
#pragma once

#include <cstdint>
#include <optional>
#include <string_view>

namespace cabin_sim {

struct AckTiming {
  std::uint32_t seq = 0;
  double hub_to_seat_ms = 0;
  double in_seat_ms = 0;
  double handoff_ms = 0;  // of in_seat_ms: until the agent's loop thread got to the sample
};

// From an agent's "lockout_ack" message ("lockout seq 12 acknowledged: hub_to_seat_ms=2.310
// in_seat_ms=0.420 handoff_ms=0.300"); nullopt for any other text or a value that is not a finite
// number >= 0, or a hand-off longer than the seat's whole part.
std::optional<AckTiming> parse_ack_timing(std::string_view message);

struct AckSplit {
  double hub_to_seat_ms = 0;
  double in_seat_ms = 0;
  double handoff_ms = 0;
  double seat_to_hub_ms = 0;
};

// The hub's whole (ms resolution) split into its three parts. The way back is what is left,
// never below 0: the hub's millisecond stamps can make the remainder a fraction of a ms negative.
AckSplit split_ack(double hub_measured_ms, const AckTiming& seat);

}  // namespace cabin_sim
