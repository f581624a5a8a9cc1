// What the processes cost the machine over the flight: CPU (from /proc/PID/stat, against the
// readings taken when the flight started), RSS and PSS, and the scheduling the kernel gave them.
#include <chrono>

#include "cabin.hpp"

namespace cabin_sim::detail {
namespace {

struct Totals {
  std::vector<double> agent_cpu, agent_rss, agent_pss, board_cpu, board_pss;
  double cabin_cpu = 0, cabin_rss = 0, cabin_pss = 0, boards_cpu = 0;
};

// CPU since the flight started, % of one core; nullopt without a reading from then.
struct CpuSince {
  const std::map<pid_t, Usage>& start;
  double window_s;
  std::optional<double> operator()(pid_t pid, const Usage& now) const {
    const auto it = start.find(pid);
    if (it == start.end() || window_s <= 0) return std::nullopt;
    return 100.0 * (now.cpu_s - it->second.cpu_s) / window_s;
  }
};

void add_agent(Process& agent, const CpuSince& cpu_pct, Totals& t) {
  if (!agent.running()) return;
  const std::optional<Usage> u = read_usage(agent.pid());
  if (!u) return;
  t.agent_rss.push_back(u->rss_mb);
  t.agent_pss.push_back(u->pss_mb);
  t.cabin_rss += u->rss_mb;
  t.cabin_pss += u->pss_mb;
  if (auto c = cpu_pct(agent.pid(), *u)) {
    t.agent_cpu.push_back(*c);
    t.cabin_cpu += *c;
  }
}

void add_board(const Process& board, const CpuSince& cpu_pct, Totals& t) {
  const std::optional<Usage> u = read_usage(board.pid());
  if (!u) return;
  t.board_pss.push_back(u->pss_mb);
  if (auto c = cpu_pct(board.pid(), *u)) {
    t.board_cpu.push_back(*c);
    t.boards_cpu += *c;
  }
}

// Null when the hub is down (`hub` null) or gone.
ojson add_hub(const Process* hub, const CpuSince& cpu_pct, Totals& t) {
  if (hub == nullptr) return nullptr;
  const std::optional<Usage> u = read_usage(hub->pid());
  if (!u) return nullptr;
  const std::optional<double> c = cpu_pct(hub->pid(), *u);
  t.cabin_rss += u->rss_mb;
  t.cabin_pss += u->pss_mb;
  if (c) t.cabin_cpu += *c;
  return {{"cpu_pct", c ? ojson(round2(*c)) : ojson(nullptr)},
          {"rss_mb", round2(u->rss_mb)},
          {"pss_mb", round2(u->pss_mb)}};
}

int count_fifo(const std::vector<pid_t>& pids) {
  int n = 0;
  for (pid_t pid : pids) {
    if (auto p = fifo_priority_of(pid); p && *p > 0) ++n;
  }
  return n;
}

}  // namespace

ojson Cabin::measure_resources() {
  const double window_s = std::chrono::duration<double>(Clock::now() - usage_start_at_).count();
  const CpuSince cpu_pct{usage_start_, window_s};
  Totals t;
  for (auto& s : seats_) {
    add_agent(*s->agent, cpu_pct, t);
    add_board(*s->board, cpu_pct, t);
  }
  ojson hub = add_hub(hub_down_ ? nullptr : hub_.get(), cpu_pct, t);
  return {{"window_s", round1(window_s)},
          {"agent",
           {{"cpu_pct", summary_json(t.agent_cpu)},
            {"rss_mb", summary_json(t.agent_rss)},
            {"pss_mb", summary_json(t.agent_pss)}}},
          {"hub", hub},
          {"cabin",
           {{"cpu_pct_of_one_core", round2(t.cabin_cpu)},
            {"rss_mb", round2(t.cabin_rss)},
            {"pss_mb", round2(t.cabin_pss)},
            {"what", "hub + seat agents (the processes that run on board)"}}},
          {"board_simulators",
           {{"cpu_pct_total", round2(t.boards_cpu)},
            {"cpu_pct", summary_json(t.board_cpu)},
            {"pss_mb", summary_json(t.board_pss)}}},
          {"scheduling", scheduling_json()}};
}

// What the kernel says the processes run at, read while they still run: a refused real-time
// priority is said, not assumed.
ojson Cabin::scheduling_json() {
  std::vector<pid_t> agents, boards;
  for (auto& s : seats_) {
    if (s->agent->running()) agents.push_back(s->agent->pid());
    boards.push_back(s->board->pid());
  }
  const int hub_fifo = hub_down_ ? -1 : fifo_priority_of(hub_->pid()).value_or(-1);
  const int agents_fifo = count_fifo(agents);
  const bool hub_short = !hub_down_ && hub_fifo != o_.realtime_priority;
  if (o_.realtime_priority > 0 && (agents_fifo < static_cast<int>(agents.size()) || hub_short)) {
    event("real-time priority " + std::to_string(o_.realtime_priority) + " not in effect (" +
          std::to_string(agents_fifo) + " of " + std::to_string(agents.size()) +
          " agents; SCHED_FIFO needs CAP_SYS_NICE): the figures are at normal priority");
  }
  return {{"realtime_priority_requested", o_.realtime_priority},
          {"hub_fifo_priority", hub_fifo >= 0 ? ojson(hub_fifo) : ojson(nullptr)},
          {"agents", agents.size()},
          {"agents_fifo", agents_fifo},
          {"board_simulators", boards.size()},
          {"board_simulators_fifo", count_fifo(boards)},
          {"board_simulators_niceness", board_scheduling().niceness}};
}

}  // namespace cabin_sim::detail
