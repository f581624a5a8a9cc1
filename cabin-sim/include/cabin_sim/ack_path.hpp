// Where a lockout acknowledgement's time goes. Each seat agent logs, per lockout change it applies,
// the time from the hub's write to the sample's arrival (hub_to_seat_ms) and from its arrival to
// the acknowledging status written (in_seat_ms); the hub measures the whole, from its change to
// the status's arrival. The rest is the way back (seat_to_hub_ms). A vent's time is split the
// same way: each agent logs, for the frame that put it in a safe state, when it read the frame
// and how long it took to decide and to hand the command to the port; the board's events give the
// crossing and the moment it applied the vents. Pure.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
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

struct VentTiming {
  std::string state;  // the safe state entered, "depressurized" for a decompression
  double frame_read_wall_ms = 0;
  double decide_ms = 0;
  double write_ms = 0;
};

// From an agent's "safe_state_command" message ("depressurized: command to the board:
// frame_read_wall_ms=1797211266355.342 decide_ms=0.098 write_ms=0.006 queued_writes=1"); nullopt
// for any other text or a value that is not a finite number >= 0.
std::optional<VentTiming> parse_vent_timing(std::string_view message);

struct VentSplit {
  double crossing_to_frame_ms = 0;  // the board's next sample, the line, the agent's wake-up
  double in_agent_ms = 0;           // decided and handed to the port
  double command_to_board_ms = 0;   // the line back and the board applying it
};

// A vent (crossing to both vents applied, wall ms) split by the agent's timing. A frame read
// before the true crossing (the seat's sensor crossed first) counts 0 to the first part; the
// command's way to the board is what is left after the agent handed it on, never below 0.
VentSplit split_vent(double crossing_wall_ms, double applied_wall_ms, const VentTiming& agent);

}  // namespace cabin_sim
