// What the seat agents' JSON logs say, for the report: each acknowledgement's and each vent's
// timing (docs/cabin-sim.md, "Where an acknowledgement's time goes") and the supervisor's
// transitions. Each function reads one log's text. Private to cabin_sim_run.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <utility>

#include "cabin_sim/ack_path.hpp"
#include "run_support.hpp"

namespace cabin_sim::detail {

// By seat id and lockout seq.
using AckTimings = std::map<std::pair<std::string, std::uint32_t>, AckTiming>;

// Adds the log's "lockout_ack" lines to `out`; a seq the seat already has is kept as it was (a
// restarted agent repeats the acknowledgement of the lockout in force).
void add_ack_timings(const std::string& log_text, const std::string& seat_id, AckTimings& out);

// The log's "safe_state_command" line for its first depressurized frame after the seat's
// crossing (or just before it, when its own sensor crossed first).
std::optional<VentTiming> vent_timing_after(const std::string& log_text, double crossing_wall_ms);

// Appends the log's "safety" transitions ({agent_start, ts, to, cause}) to `out`, up to 40 in all.
void add_safety_transitions(const std::string& log_text, int agent_start, ojson& out);

}  // namespace cabin_sim::detail
