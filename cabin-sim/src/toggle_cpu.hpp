// Where the machine's CPU goes while a lockout toggle is acknowledged: each cabin process's
// threads by kind, read just before the request and again once cabin-sim has seen every seat
// acknowledge, and the same over as long a quiet spell. Private to cabin_sim_run.
#pragma once

#include <memory>
#include <vector>

#include "cabin_records.hpp"
#include "cabin_sim/process.hpp"
#include "run_support.hpp"

namespace cabin_sim::detail {

struct ToggleCpu {
  double window_ms = 0;
  double agents_loop_ms = 0, agents_dds_ms = 0, hub_loop_ms = 0, hub_dds_ms = 0;
  double boards_ms = 0, cabin_sim_ms = 0;
  double total_ms() const;
  ToggleCpu operator-(const ToggleCpu& o) const;
};

struct ToggleAndQuiet {
  ToggleCpu toggle, quiet;
};

// The thread clocks of every cabin process running when they are opened, and of cabin-sim.
struct CabinClocks {
  std::vector<std::unique_ptr<ThreadCpuClock>> agents, boards;
  std::unique_ptr<ThreadCpuClock> hub, self;
  ToggleCpu read() const;
};

// `hub` is null when the hub is down.
CabinClocks open_clocks(const Seats& seats, Process* hub);

// The report's benchmark.cpu_per_toggle_ms; null without a measured toggle.
ojson toggle_cpu_json(const std::vector<ToggleAndQuiet>& measured);

}  // namespace cabin_sim::detail
