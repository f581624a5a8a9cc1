// One simulated cabin flight, end to end, with every process as it runs on board: a cabin-hub,
// and per seat a seat-board-sim (the seat's boards and physics, on a pseudo-terminal) and a
// seat-agent (on that pty, on DDS over loopback). cabin-sim directs it from a scenario: it
// seats passengers and moves them through the board simulators' stdin, flies the phases and
// lockouts through the hub's control socket, and injects the faults; then it reports comfort,
// lockout acknowledgement and compliance, venting, frames, findings and resources, and the
// checks the cabin tests assert on. docs/cabin-sim.md.
//
//   cabin_sim::RunOptions o;  o.seats = 30;  o.speed = 60;
//   o.scenario = cabin_sim::FlightScenario::load("config/cabin-scenarios/normal-flight.scn");
//   nlohmann::ordered_json report = cabin_sim::run_cabin(o, stop_flag, std::cerr);
//
// Throws std::runtime_error when the cabin cannot be started (a binary missing, the hub not
// answering); everything that goes wrong later is in the report (`checks`, `errors`).
#pragma once

#include <atomic>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <ostream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "cabin_sim/flight_scenario.hpp"

namespace cabin_sim {

struct Binaries {
  std::string cabin_hub;
  std::string seat_agent;
  std::string seat_board_sim;
  std::string dds_profiles;                  // Fast DDS XML profiles (loopback)
  std::string cabin_pki;                     // makes the flight's throwaway PKI
  std::string cabin_discovery_server;        // the backup discovery server (--discovery-backup)
  std::string cabin_panel;                   // the crew's panel (--panel)
  std::string openssl = "/usr/bin/openssl";  // the panel's self-signed certificate
};

struct RunOptions {
  FlightScenario scenario;
  std::string scenario_name = "normal-flight";
  int seats = 30;
  double speed = 60;  // flight seconds per wall second
  std::uint64_t seed = 1;
  int domain = -1;  // DDS domain id; -1: derived from the PID (100..199)
  Binaries binaries;
  std::string work_dir;  // empty: a fresh /tmp/cabin-sim-XXXXXX
  // The hub's database; empty: cabin.db in the work directory. An aircraft's file, kept from
  // flight to flight (fleet-sim), holds earlier flights too.
  std::string hub_db;
  // Who sits where (population.hpp seat_passengers); empty: drawn from the seed.
  std::string passengers_file;
  // The seat units installed (seat id, serial); the others are "SIM-<seat>".
  std::vector<std::pair<std::string, std::string>> units;
  bool keep_work_dir = false;
  bool progress = true;  // a progress line on the progress stream
  double rate_hz = 25;   // board frame rate
  // > 0: the hub and the seat agents run SCHED_FIFO at this priority (docs/cabin-sim.md,
  // "Scheduling"); 0: normal priority.
  int realtime_priority = 0;
  // false: a throwaway PKI in the work directory (cabin-pki), every process with --security;
  // true: no DDS Security (--insecure), for the comparison in the system benchmark.
  bool insecure = false;
  // kNetns: the hub and each seat (agent and board) in a network namespace of its own, on a
  // bridge, with the `cabin` DDS profile (docs/cabin-sim.md, "Hosts as network namespaces").
  enum class Hosts : std::uint8_t { kProcesses, kNetns };
  Hosts hosts = Hosts::kProcesses;
  // "hub_peers": simple discovery toward the hub, which listens on the domain's first discovery
  // port, and each seat announces itself there only (seats never meet, nor authenticate each
  // other); "simple": every node finds every node; "server": the hub is the cabin's discovery
  // server and every seat a client of it (docs/cabin-network.md "Discovery"). Fast DDS 2.9 runs
  // "server" only with insecure.
  std::string discovery = "hub_peers";
  // With "server": a second discovery server (cabin-discovery-server, server 1) on a node of its
  // own ("backup"), every seat a client of both; the scenario's `lose_node backup` loses it.
  bool discovery_backup = false;
  // "HOST:PORT" (IPv4; port 0: any free one): cabin-panel serves the crew's panel there, and
  // panel.json in the work directory names its URL and a demo crew login; empty: no panel.
  std::string panel;
  // Bounds the checks hold the cabin to (wall time).
  double ack_bound_ms = 1000;      // every seat has acknowledged a lockout change
  double compliance_bound_s = 30;  // every seat is at its take-off/landing state
  double startup_timeout_s = 120;  // until the hub hears every seat
};

// The machine refused what --hosts netns needs (CAP_NET_ADMIN, iproute2, nftables).
class HostsError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

nlohmann::ordered_json run_cabin(const RunOptions& options, const std::atomic<bool>& stop,
                                 std::ostream& progress);

}  // namespace cabin_sim
