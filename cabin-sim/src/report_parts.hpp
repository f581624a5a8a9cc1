// The parts the report splits acknowledgements and vents into, gathered over many of them and
// summarised. Private to cabin_sim_run.
#pragma once

#include <vector>

#include "agent_logs.hpp"
#include "cabin_records.hpp"
#include "run_support.hpp"

namespace cabin_sim::detail {

// The three parts of every acknowledgement of a lockout change that a seat's log explains.
struct AckParts {
  std::vector<double> hub_to_seat, in_seat, handoff, seat_to_hub;
  void add(const AckSplit& a);
  ojson json() const;
};

// Adds the parts of each seat's acknowledgement of `w` to `all` (and to `bench` when given);
// `slowest` gets the parts of the seat the change's all-seats figure waited for.
void add_ack_parts(const LockoutWatch& w, const AckTimings& t, AckParts& all, AckParts* bench,
                   AckParts* slowest);

struct VentParts {
  std::vector<double> crossing_to_frame, in_agent, command_to_board;
  void add(const VentSplit& v);
  ojson json() const;
};

}  // namespace cabin_sim::detail
