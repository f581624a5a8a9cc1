// The system benchmark: lockout on, off, on, ... each waited for until every seat has
// acknowledged it, then a short gap; and the CPU each kind of thread had meanwhile.
#include <unistd.h>

#include <algorithm>
#include <thread>

#include "cabin.hpp"
#include "toggle_cpu.hpp"

namespace cabin_sim::detail {
namespace {

// The same length of quiet in the middle of the gap: what the cabin uses anyway.
ToggleAndQuiet measure_quiet(const CabinClocks& clocks, ToggleCpu toggle, double gap_ms) {
  std::this_thread::sleep_for(ms_duration(std::max(0.0, (gap_ms - toggle.window_ms) / 2)));
  const ToggleCpu quiet_start = clocks.read();
  const auto quiet_from = Clock::now();
  std::this_thread::sleep_until(quiet_from + ms_duration(toggle.window_ms));
  ToggleCpu quiet = clocks.read() - quiet_start;
  quiet.window_ms = ms_since(quiet_from);
  return {toggle, quiet};
}

}  // namespace

double ToggleCpu::total_ms() const {
  return agents_loop_ms + agents_dds_ms + hub_loop_ms + hub_dds_ms + boards_ms + cabin_sim_ms;
}

ToggleCpu ToggleCpu::operator-(const ToggleCpu& o) const {
  return {0,
          agents_loop_ms - o.agents_loop_ms,
          agents_dds_ms - o.agents_dds_ms,
          hub_loop_ms - o.hub_loop_ms,
          hub_dds_ms - o.hub_dds_ms,
          boards_ms - o.boards_ms,
          cabin_sim_ms - o.cabin_sim_ms};
}

ToggleCpu CabinClocks::read() const {
  constexpr double kMs = 1e-6;
  ToggleCpu c;
  for (const auto& a : agents) {
    const ThreadCpuClock::Reading r = a->read();
    c.agents_loop_ms += static_cast<double>(r.main_ns) * kMs;
    c.agents_dds_ms += static_cast<double>(r.others_ns) * kMs;
  }
  for (const auto& b : boards) {
    const ThreadCpuClock::Reading r = b->read();
    c.boards_ms += static_cast<double>(r.main_ns + r.others_ns) * kMs;
  }
  if (hub) {
    const ThreadCpuClock::Reading r = hub->read();
    c.hub_loop_ms = static_cast<double>(r.main_ns) * kMs;
    c.hub_dds_ms = static_cast<double>(r.others_ns) * kMs;
  }
  const ThreadCpuClock::Reading r = self->read();
  c.cabin_sim_ms = static_cast<double>(r.main_ns + r.others_ns) * kMs;
  return c;
}

CabinClocks open_clocks(const Seats& seats, Process* hub) {
  CabinClocks c;
  for (const auto& s : seats) {
    if (s->agent && s->agent->running())
      c.agents.push_back(std::make_unique<ThreadCpuClock>(s->agent->pid()));
    if (s->board && s->board->running())
      c.boards.push_back(std::make_unique<ThreadCpuClock>(s->board->pid()));
  }
  if (hub) c.hub = std::make_unique<ThreadCpuClock>(hub->pid());
  c.self = std::make_unique<ThreadCpuClock>(::getpid());
  return c;
}

ojson toggle_cpu_json(const std::vector<ToggleAndQuiet>& measured) {
  if (measured.empty()) return nullptr;
  const double cores = static_cast<double>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
  // A kind's CPU in the toggle's window, and in the quiet window scaled to the same length.
  const auto kind = [&](auto of) {
    std::vector<double> toggle, quiet;
    for (const auto& [t, q] : measured) {
      toggle.push_back(of(t));
      quiet.push_back(q.window_ms > 0 ? of(q) * t.window_ms / q.window_ms : 0.0);
    }
    return ojson{{"toggle", summary_json(toggle)}, {"quiet", summary_json(quiet)}};
  };
  std::vector<double> window, busy_toggle, busy_quiet;
  for (const auto& [t, q] : measured) {
    window.push_back(t.window_ms);
    busy_toggle.push_back(100.0 * t.total_ms() / (t.window_ms * cores));
    if (q.window_ms > 0) busy_quiet.push_back(100.0 * q.total_ms() / (q.window_ms * cores));
  }
  return {{"what",
           "CPU ms each kind of thread had from a toggle's request until cabin-sim saw every "
           "seat acknowledge (the window; it looks every 10 ms), and in as long a quiet spell "
           "in the gap before the next toggle; the toggle's cost is the difference"},
          {"cores", cores},
          {"window", summary_json(window)},
          {"agents_loop", kind([](const ToggleCpu& c) { return c.agents_loop_ms; })},
          {"agents_dds", kind([](const ToggleCpu& c) { return c.agents_dds_ms; })},
          {"hub_loop", kind([](const ToggleCpu& c) { return c.hub_loop_ms; })},
          {"hub_dds", kind([](const ToggleCpu& c) { return c.hub_dds_ms; })},
          {"boards", kind([](const ToggleCpu& c) { return c.boards_ms; })},
          {"cabin_sim", kind([](const ToggleCpu& c) { return c.cabin_sim_ms; })},
          {"all", kind([](const ToggleCpu& c) { return c.total_ms(); })},
          {"busy_pct_of_all_cores",
           {{"toggle", summary_json(busy_toggle)}, {"quiet", summary_json(busy_quiet)}}}};
}

void Cabin::run_toggles(int count, double gap_ms) {
  event("lockout benchmark: " + std::to_string(count) + " toggles");
  const CabinClocks clocks = open_clocks(seats_, hub_down_ ? nullptr : hub_.get());
  int done = 0;
  for (int i = 0; i < count && !stop_; ++i) {
    const bool on = i % 2 == 0;
    json request = {{"cmd", "lockout"}, {"on", on}, {"actor", "cabin-sim"}};
    if (on) request["reason"] = "crew";
    pending_cause_ = "benchmark";
    pending_bench_ = true;
    const ToggleCpu before = clocks.read();
    const auto sent = Clock::now();
    if (!control(request.dump())) continue;
    wait_for_bench_ack(sent);
    ++done;
    const auto gap_end = Clock::now() + ms_duration(gap_ms);
    if (bench_acked()) {
      ToggleCpu toggle = clocks.read() - before;
      toggle.window_ms = ms_since(sent);
      toggle_cpu_.push_back(measure_quiet(clocks, toggle, gap_ms));
    }
    wait_until(gap_end);
  }
  pending_bench_ = false;
  event("lockout benchmark: " + std::to_string(done) + " toggles done");
}

bool Cabin::bench_acked() const {
  return !watches_.empty() && watches_.back().bench && watches_.back().all_acked_ms;
}

// Bounded: three times the acknowledgement bound.
void Cabin::wait_for_bench_ack(Clock::time_point sent) {
  const auto deadline = sent + ms_duration(o_.ack_bound_ms * 3);
  while (Clock::now() < deadline && !stop_) {
    poll(/*force=*/true);
    if (bench_acked()) return;
    std::this_thread::sleep_for(milliseconds(static_cast<int>(kWatchPollMs)));
  }
}

}  // namespace cabin_sim::detail
