// fleet-sim: the fleet's main job. A ground (PostgreSQL and fleet-server) and two or more
// simulated cabins flying a rotation in which passengers change aircraft and a seat unit moves
// from one aircraft to another, the gate link cut mid-sync at random. docs/fleet.md "fleet-sim".
//
//   fleet-sim --seats 6                 # two aircraft, two legs: a few minutes
//   fleet-sim --aircraft 3 --legs 3 --json
//
// Exit codes: 0 every check passed; 1 a check failed (the report says which, the work directory
// is kept); 2 bad arguments, a --work-dir that is not empty, or the ground could not be started.
#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <iostream>

#include "common/files.hpp"
#include "common/version.hpp"
#include "fleet_sim/fleet_run.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

std::string locate(const std::string& bin_dir, const std::string& name, const char* built) {
  return bin_dir.empty() ? std::string(built) : bin_dir + "/" + name;
}

void print_text(const nlohmann::ordered_json& r) {
  const auto& rec = r["records"];
  const auto& pro = r["profiles"];
  const auto& units = r["units_moved"];
  const auto& sync = r["sync"];
  std::printf("\nfleet-sim: %d aircraft, %d flights of %d seats, %.0f s\n",
              r["aircraft"].get<int>(), r["flights"].get<int>(), r["seats"].get<int>(),
              r["wall_s"].get<double>());
  std::printf("  records      %lld produced, %lld on the ground, %lld lost, %lld duplicated\n",
              rec["produced"].get<long long>(), rec["on_ground"].get<long long>(),
              rec["lost"].get<long long>(), rec["duplicated"].get<long long>());
  std::printf("  profiles     %d of %d returning passengers started warm\n",
              pro["started_warm"].get<int>(), pro["returning_passengers"].get<int>());
  std::printf("  units moved  %d, calibration followed %d\n", units["count"].get<int>(),
              units["calibration_followed"].get<int>());
  std::printf("  sync         %lld batches, %d runs, %d cut, %d resumed after a cut\n",
              sync["batches"].get<long long>(), sync["runs"].get<int>(), sync["cut"].get<int>(),
              sync["resumed_after_cut"].get<int>());
  for (const auto& [name, c] : r["checks"].items()) {
    std::printf("  %s %-28s %s\n", c["passed"].get<bool>() ? "ok  " : "FAIL", name.c_str(),
                c["detail"].get<std::string>().c_str());
  }
  for (const auto& e : r["errors"]) std::printf("  error: %s\n", e.get<std::string>().c_str());
  if (!r["work_dir"].is_null()) {
    std::printf("  work directory kept: %s\n", r["work_dir"].get<std::string>().c_str());
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fleet-sim: a ground and simulated cabins flying a rotation, synced at the gates"};
  common::add_version_flag(app, "fleet-sim");
  fleet_sim::FleetOptions o;
  std::string bin_dir;
  bool json_out = false;
  bool quiet = false;
  std::string report_path;
  app.add_option("--aircraft", o.rotation.aircraft, "aircraft in the fleet")
      ->check(CLI::Range(2, 8));
  app.add_option("--legs", o.rotation.legs, "legs each aircraft flies")->check(CLI::Range(2, 10));
  app.add_option("--seats", o.rotation.seats, "seats per cabin")->check(CLI::Range(2, 60));
  app.add_option("--seed", o.rotation.seed, "the rotation, the passengers and the cuts");
  app.add_option("--speed", o.speed, "cabin-sim --speed: flight seconds per wall second")
      ->check(CLI::Range(10.0, 1000.0));
  app.add_option("--cut-chance", o.cut_chance,
                 "the chance that a gate-sync run has its link cut at a random byte")
      ->check(CLI::Range(0.0, 1.0));
  app.add_option("--domain", o.first_domain,
                 "DDS domain of the first aircraft, the others after it (default: from the PID)")
      ->check(CLI::Range(0, 224));
  app.add_option("--work-dir", o.work_dir, "logs, databases, certificates (default: a temp dir)");
  app.add_flag("--keep", o.keep_work_dir, "keep the work directory even when every check passed");
  app.add_option("--bin-dir", bin_dir, "where cabin-sim, cabin-hub, gate-sync... are");
  app.add_option("--postgres-bin", o.binaries.postgres_bin_dir, "initdb and postgres");
  app.add_flag("--json", json_out, "print the report as one JSON object");
  app.add_option("--report", report_path, "also write the JSON report to this file");
  app.add_flag("--quiet", quiet, "no progress lines");
  CLI11_PARSE(app, argc, argv);
  o.progress = !quiet;
  o.scenario_dir = FLEET_SIM_SCENARIO_DIR;
  o.binaries.cabin_sim = locate(bin_dir, "cabin-sim", FLEET_SIM_CABIN_SIM);
  o.binaries.cabin_hub = locate(bin_dir, "cabin-hub", FLEET_SIM_CABIN_HUB);
  o.binaries.cabin_ctl = locate(bin_dir, "cabin-ctl", FLEET_SIM_CABIN_CTL);
  o.binaries.gate_sync = locate(bin_dir, "gate-sync", FLEET_SIM_GATE_SYNC);
  o.binaries.fleet_server = locate(bin_dir, "fleet-server", FLEET_SIM_FLEET_SERVER);
  o.binaries.dds_profiles = FLEET_SIM_DDS_PROFILES;
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  nlohmann::ordered_json report;
  try {
    report = fleet_sim::run_fleet(o, g_stop, std::cerr);
  } catch (const std::exception& error) {
    std::fprintf(stderr, "fleet-sim: %s\n", error.what());
    return 2;
  }
  if (!report_path.empty()) {
    if (auto error = common::write_file_atomically(report_path, report.dump(2) + "\n")) {
      std::fprintf(stderr, "fleet-sim: cannot write the report: %s\n", error->c_str());
    }
  }
  if (json_out) {
    std::cout << report.dump(2) << std::endl;
  } else {
    print_text(report);
  }
  return report["passed"].get<bool>() ? 0 : 1;
}
