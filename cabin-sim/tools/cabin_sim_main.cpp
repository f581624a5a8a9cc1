// cabin-sim: a whole cabin, simulated, flying a whole flight with every process as on board
// (docs/cabin-sim.md).
//
//   cabin-sim                                   # 30 seats, the embedded normal flight, 60x
//   cabin-sim --seats 6 --scenario config/cabin-scenarios/decompression.scn --speed 120 --json
//
// A progress line a second on stderr; the report at the end on stdout (a table, or --json one
// object). Exit 0 when every check passed, 1 when one failed, 2 when the cabin could not start.
// SIGINT/SIGTERM stop every process it started and still print the report.
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "cabin_sim/cabin_run.hpp"
#include "common/files.hpp"
#include "common/version.hpp"
#include "default_scenario.hpp"

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop = true; }

std::string number(const nlohmann::ordered_json& j, const char* key) {
  if (!j.is_object() || !j.contains(key) || j[key].is_null()) return "-";
  char text[32];
  std::snprintf(text, sizeof text, "%.1f", j[key].get<double>());
  return text;
}

void print_table(const nlohmann::ordered_json& r) {
  std::printf("\ncabin-sim: %s, %d seats at %.0fx, seed %llu: %s\n",
              r["scenario"].get<std::string>().c_str(), r["seats"].get<int>(),
              r["speed"].get<double>(), r["seed"].get<unsigned long long>(),
              r["passed"].get<bool>() ? "all checks passed" : "CHECKS FAILED");
  std::printf("\n%-5s %-4s %-8s %6s  %9s %9s %8s  %8s %7s\n", "seat", "pax", "posture", "recl",
              "BRD% bef", "BRD% aft", "change", "vent ms", "frames");
  for (const auto& s : r["per_seat"]) {
    const auto& b = s["before"];
    const auto& a = s["after"];
    char change[16] = "-";
    if (s.contains("brd_reduction_pct")) {
      std::snprintf(change, sizeof change, "%+.1f%%", -s["brd_reduction_pct"].get<double>());
    }
    std::printf("%-5s %-4s %-8s %6.0f  %9s %9s %8s  %8s %7llu\n",
                s["seat"].get<std::string>().c_str(), s["passenger"].get<std::string>().c_str(),
                s["posture"].get<std::string>().c_str(), s["recline_deg"].get<double>(),
                number(b, "true_brd_pct").c_str(), number(a, "true_brd_pct").c_str(), change,
                number(s, "vent_ms").c_str(), s["frames"].value("sent", 0ULL));
  }
  std::printf("\nlockouts (all seats acknowledged / all compliant, ms):\n");
  for (const auto& l : r["lockouts"]) {
    std::printf("  seq %-4u %-4s %-11s %-28s ack %6s  compliant %6s\n", l["seq"].get<unsigned>(),
                l["active"].get<bool>() ? "on" : "off", l["reason"].get<std::string>().c_str(),
                l["cause"].get<std::string>().c_str(), number(l, "all_acked_ms").c_str(),
                number(l, "all_compliant_ms").c_str());
  }
  if (!r["lockout_ack_ms"].is_null()) {
    const auto& a = r["lockout_ack_ms"];
    std::printf("lockout ack, all seats: p50 %.0f ms, p99 %.0f ms, max %.0f ms over %d changes\n",
                a["p50"].get<double>(), a["p99"].get<double>(), a["max"].get<double>(),
                a["count"].get<int>());
  }
  if (!r["vent_ms"].is_null()) {
    std::printf("vented after the cabin crossed 55.2 kPa: p50 %.1f ms, max %.1f ms (%d seats)\n",
                r["vent_ms"]["p50"].get<double>(), r["vent_ms"]["max"].get<double>(),
                r["vent_ms"]["seats"].get<int>());
  }
  if (!r["brd_reduction_pct"].is_null()) {
    std::printf("BRD%% reduction (true, before -> after): median %.1f %%, min %.1f %%\n",
                r["brd_reduction_pct"]["median"].get<double>(),
                r["brd_reduction_pct"]["min"].get<double>());
  }
  const auto& f = r["frames"];
  std::printf("frames: %llu sent, %llu processed, %llu dropped, %llu sequence gaps\n",
              f["sent"].get<unsigned long long>(), f["processed"].get<unsigned long long>(),
              f["dropped"].get<unsigned long long>(), f["sequence_gaps"].get<unsigned long long>());
  const auto& res = r["resources"];
  if (!res["agent"]["pss_mb"].is_null()) {
    std::printf(
        "per agent: CPU %.2f %% (median), RSS %.1f MB, PSS %.1f MB (median); cabin (hub + "
        "agents): %.1f %% of one core, PSS %.0f MB\n",
        res["agent"]["cpu_pct"].is_null() ? 0.0 : res["agent"]["cpu_pct"]["p50"].get<double>(),
        res["agent"]["rss_mb"]["p50"].get<double>(), res["agent"]["pss_mb"]["p50"].get<double>(),
        res["cabin"]["cpu_pct_of_one_core"].get<double>(), res["cabin"]["pss_mb"].get<double>());
  }
  std::printf("\nfindings and records in the hub's database:\n");
  const auto& database = r["database"];
  if (database.contains("records")) {
    for (const auto& [kind, count] : database["records"].items()) {
      std::printf("  %-14s %d\n", kind.c_str(), count.get<int>());
    }
  }
  std::printf("\nchecks:\n");
  for (const auto& [name, c] : r["checks"].items()) {
    std::printf("  %-4s %-28s %s\n", c["passed"].get<bool>() ? "ok" : "FAIL", name.c_str(),
                c["detail"].get<std::string>().c_str());
  }
  for (const auto& e : r["errors"]) std::printf("  error: %s\n", e.get<std::string>().c_str());
  if (!r["work_dir"].is_null()) {
    std::printf("\nlogs, configurations and the database: %s\n",
                r["work_dir"].get<std::string>().c_str());
  }
}

// The other processes: --bin-dir, else next to this executable, else this build tree's.
std::string locate(const std::string& bin_dir, const char* name, const char* built) {
  if (!bin_dir.empty()) return bin_dir + "/" + name;
  std::error_code ec;
  const auto self = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    const auto beside = self.parent_path() / name;
    if (std::filesystem::exists(beside)) return beside.string();
  }
  return built;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"A simulated cabin: hub, seat agents and seat boards as processes, one flight"};
  common::add_version_flag(app, "cabin-sim");
  cabin_sim::RunOptions o;
  std::string scenario_path;
  std::string bin_dir;
  bool json_out = false;
  std::string report_path;
  bool quiet = false;
  app.add_option("--seats", o.seats, "seats in the cabin (rows of six)")->check(CLI::Range(1, 200));
  app.add_option("--scenario", scenario_path,
                 "cabin scenario file (default: the embedded normal flight; others in " +
                     std::string(CABIN_SIM_SCENARIO_DIR) + ")")
      ->check(CLI::ExistingFile);
  app.add_option("--speed", o.speed, "flight seconds per wall second")
      ->check(CLI::Range(1.0, 1000.0));
  app.add_option("--seed", o.seed, "the population and the sensors' noise");
  app.add_option("--domain", o.domain, "DDS domain id (default: from the PID, 100..199)")
      ->check(CLI::Range(0, 232));
  app.add_option("--rate", o.rate_hz, "board frame rate, Hz")->check(CLI::Range(1.0, 112.0));
  app.add_option("--realtime-priority", o.realtime_priority,
                 "run the hub and the seat agents SCHED_FIFO at this priority, as on board "
                 "(0: normal priority; needs CAP_SYS_NICE)")
      ->check(CLI::Range(0, 90));
  app.add_option("--ack-bound-ms", o.ack_bound_ms,
                 "a lockout change must be acknowledged by "
                 "every seat within this");
  app.add_option("--compliance-bound-s", o.compliance_bound_s,
                 "every seat must reach its take-off/landing state within this");
  app.add_option("--work-dir", o.work_dir, "logs, configurations, database (default: a temp dir)");
  app.add_flag("--keep", o.keep_work_dir, "keep the work directory even when every check passed");
  app.add_option("--bin-dir", bin_dir, "where cabin-hub, seat-agent and seat-board-sim are");
  app.add_option("--hub-db", o.hub_db,
                 "the hub's database (default: cabin.db in the work directory); an aircraft's "
                 "file kept from flight to flight");
  app.add_option("--passengers", o.passengers_file,
                 "who sits where, one a line in cabin order: PASSENGER_ID BODY POSTURE "
                 "RECLINE_DEG (default: drawn from --seed)")
      ->check(CLI::ExistingFile);
  std::vector<std::string> units;
  app.add_option("--unit", units,
                 "SEAT=SERIAL: the seat unit installed there (repeatable; default SIM-<seat>)");
  app.add_flag("--insecure", o.insecure,
               "no DDS Security (default: a throwaway PKI in the work directory), to compare");
  std::string hosts = "processes";
  app.add_option("--hosts", hosts,
                 "processes: all on this machine's loopback; netns: the hub and each seat in a "
                 "network namespace of its own, on a bridge (needs root)")
      ->check(CLI::IsMember({"processes", "netns"}));
  app.add_option("--discovery", o.discovery,
                 "hub_peers (default: each seat announces itself to the hub only and never "
                 "meets another seat), simple (every node finds every node) or server (the "
                 "hub is the discovery server, the seats its clients; with --insecure on Fast "
                 "DDS 2.9)")
      ->check(CLI::IsMember({"hub_peers", "simple", "server"}));
  app.add_flag("--discovery-backup", o.discovery_backup,
               "with --discovery server: a second discovery server on a node of its own, the "
               "seats clients of both (the scenario's `lose_node backup` loses it)");
  app.add_option("--panel", o.panel,
                 "HOST:PORT: run cabin-panel there beside the cabin (port 0: any); panel.json in "
                 "the work directory names its URL and a demo crew login");
  app.add_flag("--json", json_out, "print the report as one JSON object");
  app.add_option("--report", report_path, "also write the JSON report to this file");
  app.add_flag("--quiet", quiet, "no progress display");
  CLI11_PARSE(app, argc, argv);

  o.progress = !quiet;
  for (const std::string& unit : units) {
    const auto equals = unit.find('=');
    if (equals == std::string::npos) {
      std::fprintf(stderr, "cabin-sim: --unit '%s' is not SEAT=SERIAL\n", unit.c_str());
      return 2;
    }
    o.units.emplace_back(unit.substr(0, equals), unit.substr(equals + 1));
  }
  o.hosts = hosts == "netns" ? cabin_sim::RunOptions::Hosts::kNetns
                             : cabin_sim::RunOptions::Hosts::kProcesses;
  if (o.discovery == "server" && !o.insecure) {
    std::fprintf(stderr,
                 "cabin-sim: --discovery server needs --insecure: Fast DDS 2.9's discovery "
                 "server authenticates nobody, so a secured cabin on it finds nothing "
                 "(docs/cabin-network.md \"Discovery\")\n");
    return 2;
  }
  if (o.discovery_backup && o.discovery != "server") {
    std::fprintf(stderr, "cabin-sim: --discovery-backup needs --discovery server\n");
    return 2;
  }
  o.binaries = {locate(bin_dir, "cabin-hub", CABIN_SIM_HUB),
                locate(bin_dir, "seat-agent", CABIN_SIM_AGENT),
                locate(bin_dir, "seat-board-sim", CABIN_SIM_BOARD),
                CABIN_SIM_DDS_PROFILES,
                locate(bin_dir, "cabin-pki", CABIN_SIM_PKI),
                locate(bin_dir, "cabin-discovery-server", CABIN_SIM_DISCOVERY_SERVER),
                locate(bin_dir, "cabin-panel", CABIN_SIM_PANEL),
                "/usr/bin/openssl"};
  try {
    if (scenario_path.empty()) {
      o.scenario = cabin_sim::FlightScenario::parse(cabin_sim::kDefaultScenario,
                                                    "normal-flight.scn (embedded)");
      o.scenario_name = cabin_sim::kDefaultScenarioName;
    } else {
      o.scenario = cabin_sim::FlightScenario::load(scenario_path);
      o.scenario_name = std::filesystem::path(scenario_path).stem().string();
    }
  } catch (const std::exception& error) {
    std::fprintf(stderr, "cabin-sim: %s\n", error.what());
    return 2;
  }
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
  std::signal(SIGPIPE, SIG_IGN);

  nlohmann::ordered_json report;
  try {
    report = cabin_sim::run_cabin(o, g_stop, std::cerr);
  } catch (const cabin_sim::HostsError& error) {
    std::fprintf(stderr, "\ncabin-sim: %s\n", error.what());
    return 3;
  } catch (const std::exception& error) {
    std::fprintf(stderr, "\ncabin-sim: %s\n", error.what());
    return 2;
  }
  if (!report_path.empty()) {
    if (auto error = common::write_file_atomically(report_path, report.dump(2) + "\n")) {
      std::fprintf(stderr, "cabin-sim: cannot write the report: %s\n", error->c_str());
    }
  }
  if (json_out) {
    std::cout << report.dump(2) << std::endl;
  } else {
    print_table(report);
  }
  return report.value("passed", false) ? 0 : 1;
}
