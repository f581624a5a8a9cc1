// What a cabin run keeps of its seats, lockout changes and maintenance orders while it flies, for
// the report at the end. Private to cabin_sim_run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include "cabin_sim/population.hpp"
#include "cabin_sim/process.hpp"
#include "run_support.hpp"
#include "storage/cabin_store.hpp"

namespace cabin_sim::detail {

// One lockout change as the hub published it, and how the cabin followed.
struct LockoutWatch {
  std::uint32_t seq = 0;
  bool active = false;
  std::string reason;
  std::string cause;  // what caused it: a scenario line, the benchmark, the hub itself
  bool bench = false;
  double issued_wall_ms = 0;  // the hub's since_ms
  std::optional<double> ended_wall_ms;
  std::optional<double> all_acked_ms;      // the slowest seat's ack latency, as the hub measured
  std::optional<double> all_compliant_ms;  // from issue until the hub saw every seat compliant
  std::map<std::string, double> seat_ack_ms;
  std::map<std::string, double> seat_compliant_ms;
  // The seats connected to the hub when it was issued, less those cut off since: each must
  // acknowledge it (a seat cut off acknowledges the state it finds when it rejoins).
  std::set<std::string> expected_seats;
  bool initial = false;  // the state the hub was in when the flight started: not a change
  // The restored state a restarted hub publishes: its seats must first find and authenticate
  // the new hub, so it is held to kRejoinBoundMs, not to the acknowledgement bound.
  bool rejoin = false;
};

inline constexpr double kRejoinBoundMs = 10'000;

// A maintenance procedure ordered on seats, to find its records afterwards.
struct Maintenance {
  std::string kind;  // the hub's name: recalibrate, normalize, precondition, zero
  double ordered_wall_ms = 0;
  std::vector<std::string> seats;
};

// One seat: its files in the work directory, its two processes and what the flight did to it.
struct SeatRun {
  SeatPlan plan;
  std::string pty, rig, events, agent_config, agent_socket, status_file, outbox, calibration;
  std::unique_ptr<Process> board, agent;
  int agent_starts = 0;
  bool agent_killed = false;  // killed at some point: its frame count restarted
  bool cut_off = false;       // its link or the hub's is down
  bool unplugged = false;     // currently unplugged
  bool was_unplugged = false;
  bool seated = false;
  std::optional<double> sat_down_wall_ms;
  ojson comfort_before, comfort_after;
  std::string reported_passenger;  // from the hub at the last comfort mark
  std::optional<json> final_status;
};

using Seats = std::vector<std::unique_ptr<SeatRun>>;

// A link cut (net_cut): the seats it cut off from the hub and what each seat's agent did, as
// cabin-sim saw on the agents' control sockets (which are files: no network in between).
struct NetCut {
  std::string what;  // "seat 3A", "the hub", "the backup"
  std::vector<std::string> hosts;
  std::vector<SeatRun*> seats;
  double cut_wall_ms = 0;
  std::optional<double> restored_wall_ms;
  // From the cut until the agent held itself locked (its lockout unknown, adjustments refused).
  std::map<std::string, double> held_locked_ms;
  // From the restore until the agent knew the lockout again and the hub heard it.
  std::map<std::string, double> rejoined_ms;
  bool following = true;  // false once every seat rejoined, or the follow timed out
};

// The log of a seat agent's start-th start (1-based) in the work directory.
std::string agent_log_path(const std::string& dir, const std::string& seat_id, int start);

// The record a seat made for an ordered procedure (finished after the order, with 1 s for
// the clocks), or nullptr. The hub's `maintain` kinds are the stored ones but for the zero check.
const storage::StoredRecord* record_of(const std::vector<storage::StoredRecord>& history,
                                       const Maintenance& m, const std::string& seat);

}  // namespace cabin_sim::detail
