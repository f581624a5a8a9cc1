// The report's sections as they are gathered before they are written: the lockout changes, and
// the seats. Private to cabin_sim_run (report.cpp, report_seats.cpp).
#pragma once

#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "report_parts.hpp"
#include "run_support.hpp"

namespace cabin_sim::detail {

struct LockoutSection {
  std::vector<double> ack_all, ack_seat, compliance_all;
  std::vector<double> rejoin_all;   // a restarted hub's restored state, every seat acknowledging
  ojson lockouts = ojson::array();  // the scenario's changes (not the benchmark's)
  std::set<std::string> noncompliant;
  int unacked = 0;
  int scenario_lockouts = 0;
  int judged_lockouts = 0;
  std::vector<double> bench_all, bench_on, bench_off;
  int bench_unacked = 0;
  AckParts path_all, path_bench, path_bench_slowest;
};

struct SeatSection {
  ojson per_seat = ojson::array();
  std::vector<double> vent, reductions, measured_reductions;
  VentParts vent_parts;
  std::vector<std::string> compressor_violations, not_vented, lost_frames, wrong_passenger;
  std::uint64_t sent = 0, sent_to_agent = 0, processed = 0, dropped = 0, seq_gaps = 0;
  double max_gauge_rise = 0;
  bool frames_comparable = true;
};

// vent_ms, vent_path_ms and frames; brd_reduction_pct and measured_brd_reduction_pct.
void vent_and_frame_fields(const SeatSection& seats, ojson& report);
void comfort_fields(const SeatSection& seats, ojson& report);

}  // namespace cabin_sim::detail
