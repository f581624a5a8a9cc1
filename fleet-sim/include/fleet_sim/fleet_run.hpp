// fleet-sim's run: a ground (a PostgreSQL of its own and a fleet-server with mutual TLS) and
// two or more aircraft, each a simulated cabin (cabin-sim, every process real) with its hub's
// database kept from leg to leg, flying a rotation (rotation.hpp). At every gate each aircraft's
// cabin-hub is up and gate-sync runs through a proxy that cuts the link at a random byte; a cut
// sync is run again until it is confirmed. Before a leg the crew hands the hub the manifest, and
// the profiles of passengers who flew another aircraft come down from the ground. Then the
// report: what every hub produced against what the ground holds, who started warm, whether the
// moved unit's calibration set followed it, and the checks. docs/fleet.md "fleet-sim".
//
//   fleet_sim::FleetOptions o;  o.rotation.seats = 6;
//   nlohmann::ordered_json report = fleet_sim::run_fleet(o, stop_flag, std::cerr);
//
// Throws std::runtime_error when the ground cannot be started (PostgreSQL, fleet-server) or a
// binary is missing; a leg or a gate that goes wrong is in the report (`checks`, `errors`).
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <ostream>
#include <string>

#include "fleet_sim/rotation.hpp"

namespace fleet_sim {

struct FleetBinaries {
  std::string cabin_sim{};
  std::string cabin_hub{};
  std::string cabin_ctl{};
  std::string gate_sync{};
  std::string fleet_server{};
  std::string dds_profiles{};  // Fast DDS XML profiles (loopback), for the hub at the gate
  std::string postgres_bin_dir = "/usr/lib/postgresql/15/bin";
};

struct FleetOptions {
  RotationOptions rotation;
  double speed = 120;       // cabin-sim --speed: flight seconds per wall second
  double cut_chance = 0.5;  // each sync run: the link is cut at a random byte with this chance
  int max_sync_runs = 12;   // per gate and aircraft: a sync still cut after these has failed
  int first_domain = -1;  // the first aircraft's DDS domain, the next ones after; -1: from the PID
  std::string scenario_dir{};  // cabin-sim's scenarios: the first leg is normal-flight.scn and more
  std::string work_dir{};      // empty: a fresh /tmp/fleet-sim-XXXXXX; else an empty one
  bool keep_work_dir = false;
  bool progress = true;
  FleetBinaries binaries;
};

nlohmann::ordered_json run_fleet(const FleetOptions& options, const std::atomic<bool>& stop,
                                 std::ostream& progress);

}  // namespace fleet_sim
