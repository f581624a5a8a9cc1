// The cabin's processes: the hub, then the board simulators, then the agents on the boards'
// ptys, until the hub hears every seat; at the end, stopped in the order the report needs. One
// that dies on its own, or does not stop cleanly, is reported with how it ended and its last log
// lines, and the work directory is kept.
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "cabin.hpp"
#include "proto/discovery.hpp"

namespace cabin_sim::detail {
namespace {

// The board simulators stand in for hardware that has its own processors. At normal priority
// they run niced, so they do not take the CPU from the processes under test (hub, agents). With
// the cabin at a real-time priority they run one above it instead: hardware answers in parallel,
// and a board queued behind 30 agents' reactions would delay the very vent it is to measure.
constexpr int kBoardNiceness = 10;
// How often the flight looks for a process that died on its own: reaping is cheap, but the
// report only needs to say it, not to the millisecond.
constexpr double kChildCheckMs = 1000;

// A stop that went as asked: the process handled SIGTERM (exit 0) or died of it.
bool clean_stop(int status) {
  return (WIFEXITED(status) && WEXITSTATUS(status) == 0) ||
         (WIFSIGNALED(status) && WTERMSIG(status) == SIGTERM);
}

std::string seconds_text(milliseconds ms) {
  char text[32];
  std::snprintf(text, sizeof text, "%.1f s", static_cast<double>(ms.count()) / 1000.0);
  return text;
}

}  // namespace

// ---- start --------------------------------------------------------------------------------------

void Cabin::start() {
  start_hub();
  if (!o_.panel.empty()) start_panel();
  if (o_.discovery_backup) start_backup();
  for (auto& s : seats_) start_board(*s);
  wait_for_ptys();
  for (auto& s : seats_) start_agent(*s);
  wait_until_heard();
  startup_s_ = std::chrono::duration<double>(Clock::now() - started_).count();
  note_usage_start();
}

void Cabin::wait_for_ptys() {
  for (auto& s : seats_) {
    const auto deadline = Clock::now() + std::chrono::seconds(10);
    while (::access(s->pty.c_str(), F_OK) != 0 && Clock::now() < deadline) {
      std::this_thread::sleep_for(milliseconds(10));
    }
    if (::access(s->pty.c_str(), F_OK) != 0) {
      throw std::runtime_error("seat " + s->plan.seat_id +
                               ": the board simulator made no pty: " + death_of(*s->board));
    }
  }
}

// Every seat heard by the hub before the flight starts.
void Cabin::wait_until_heard() {
  const auto deadline = Clock::now() + s_duration(o_.startup_timeout_s);
  std::size_t heard = 0;
  while (Clock::now() < deadline && !stop_) {
    if (!hub_->running()) throw std::runtime_error("cabin-hub exited at start: " + death_of(*hub_));
    for (auto& s : seats_) throw_if_exited(*s);
    if (auto st = hub_status()) {
      heard = 0;
      for (const json& seat : (*st)["seats"]) heard += seat.value("heard", false) ? 1 : 0;
      if (heard >= seats_.size()) break;
    }
    line("starting: hub up, " + std::to_string(heard) + "/" + std::to_string(seats_.size()) +
         " seats heard");
    std::this_thread::sleep_for(milliseconds(200));
  }
  if (heard < seats_.size() && !stop_) {
    throw std::runtime_error("only " + std::to_string(heard) + " of " +
                             std::to_string(seats_.size()) + " seats were heard by the hub in " +
                             std::to_string(o_.startup_timeout_s) + " s; logs in " + dir_);
  }
}

void Cabin::throw_if_exited(SeatRun& s) {
  if (!s.agent->running()) {
    throw std::runtime_error("seat " + s.plan.seat_id +
                             ": seat-agent exited at start: " + death_of(*s.agent));
  }
  if (!s.board->running()) {
    throw std::runtime_error("seat " + s.plan.seat_id +
                             ": seat-board-sim exited at start: " + death_of(*s.board));
  }
}

// The CPU figures of the report count from here: the flight, not the start-up.
void Cabin::note_usage_start() {
  for (auto& s : seats_) {
    if (auto u = read_usage(s->agent->pid())) usage_start_[s->agent->pid()] = *u;
    if (auto u = read_usage(s->board->pid())) usage_start_[s->board->pid()] = *u;
  }
  if (auto u = read_usage(hub_->pid())) usage_start_[hub_->pid()] = *u;
  usage_start_at_ = Clock::now();
}

void Cabin::start_hub() {
  std::vector<std::string> argv{o_.binaries.cabin_hub,
                                "--db",
                                db_,
                                "--domain",
                                std::to_string(domain_),
                                "--config",
                                hub_config_,
                                "--profiles",
                                o_.binaries.dds_profiles,
                                "--control-socket",
                                hub_socket_};
  if (o_.insecure) argv.emplace_back("--insecure");
  if (o_.discovery != "simple") {
    for (const char* arg : {"--discovery", o_.discovery.c_str(), "--discovery-server-id", "0",
                            "--discovery-servers"}) {
      argv.emplace_back(arg);
    }
    argv.push_back(discovery_servers());
  }
  hub_ = std::make_unique<Process>(on_host("hub", std::move(argv)),
                                   dir_ + "/hub-" + std::to_string(++hub_starts_) + ".log",
                                   /*stdin_pipe=*/false, cabin_scheduling());
  pids_.push_back(hub_->pid());
  const auto deadline = Clock::now() + std::chrono::seconds(20);
  while (Clock::now() < deadline) {
    if (control(R"({"cmd":"ping"})")) return;
    if (!hub_->running()) break;
    std::this_thread::sleep_for(milliseconds(50));
  }
  throw std::runtime_error("the cabin hub did not answer on " + hub_socket_ + ": " +
                           death_of(*hub_));
}

// The hub: the cabin's first discovery server, or its one node for hub_peers, at server 0's port
// of the domain; the backup, server 1: on loopback, or at their addresses across namespaces.
std::string Cabin::discovery_servers() const {
  const auto entry = [&](const char* host, int id) {
    const std::string address = hosts_ ? hosts_->address_of(host) : "127.0.0.1";
    return address + ":" + std::to_string(proto::default_discovery_port(domain_, id));
  };
  return entry("hub", 0) + (o_.discovery_backup ? "," + entry(kBackupHost, 1) : "");
}

// The hub and the agents: what runs on board.
Scheduling Cabin::cabin_scheduling() const { return {.fifo_priority = o_.realtime_priority}; }

Scheduling Cabin::board_scheduling() const {
  if (o_.realtime_priority > 0) {
    return {.fifo_priority = o_.realtime_priority + 1};
  }
  return {.niceness = kBoardNiceness};
}

void Cabin::start_board(SeatRun& s) {
  char recline[16];
  std::snprintf(recline, sizeof recline, "%.0f", s.plan.recline_deg);
  s.board = std::make_unique<Process>(
      on_host(seat_host(s.plan.seat_id),
              {o_.binaries.seat_board_sim, "--protocol", "v1", "--pty-link", s.pty, "--rate",
               std::to_string(o_.rate_hz), "--seed", std::to_string(s.plan.seed), "--empty",
               "--recline", recline, "--events", s.events, "--events-stdin", "--rig-pty", s.rig}),
      dir_ + "/seat-" + s.plan.seat_id + ".board.log", /*stdin_pipe=*/true, board_scheduling());
  pids_.push_back(s.board->pid());
}

void Cabin::start_agent(SeatRun& s) {
  std::vector<std::string> argv{
      o_.binaries.seat_agent, "--seat-id", s.plan.seat_id, "--device",    s.pty,
      "--protocol",           "v1",        "--config",     s.agent_config};
  if (o_.insecure) argv.emplace_back("--insecure");
  if (o_.discovery != "simple") {
    for (const char* arg : {"--discovery", o_.discovery == "server" ? "client" : "hub_peers",
                            "--discovery-servers"}) {
      argv.emplace_back(arg);
    }
    argv.push_back(discovery_servers());
  }
  s.agent = std::make_unique<Process>(on_host(seat_host(s.plan.seat_id), std::move(argv)),
                                      agent_log_path(dir_, s.plan.seat_id, ++s.agent_starts),
                                      /*stdin_pipe=*/false, cabin_scheduling());
  pids_.push_back(s.agent->pid());
}

// ---- deaths -------------------------------------------------------------------------------------

std::string Cabin::death_of(Process& p) {
  keep_dir_ = true;
  deaths_reported_.insert(p.pid());
  return p.death_report() + "\n  the work directory is kept: " + dir_;
}

void Cabin::watch_children() {
  if (ms_since(last_child_check_) < kChildCheckMs) return;
  last_child_check_ = Clock::now();
  for (auto& s : seats_) {
    report_unexpected_exit(*s->agent, "seat " + s->plan.seat_id + ": seat-agent");
    report_unexpected_exit(*s->board, "seat " + s->plan.seat_id + ": seat-board-sim");
  }
  if (hub_) report_unexpected_exit(*hub_, "cabin-hub");
  if (panel_) report_unexpected_exit(*panel_, "cabin-panel");
  if (backup_) report_unexpected_exit(*backup_, "the backup discovery server");
}

void Cabin::report_unexpected_exit(Process& p, const std::string& what) {
  if (p.stop_requested() || deaths_reported_.contains(p.pid()) || p.running()) return;
  event(what + " exited during the flight: " + death_of(p));
}

void Cabin::stop_and_report(Process& p, const std::string& what, milliseconds grace) {
  if (!p.running()) {
    report_unexpected_exit(p, what);
    return;
  }
  const int status = p.stop(grace);
  if (p.killed_after_grace()) {
    event(what + " did not stop within " + seconds_text(grace) + " of SIGTERM: " + death_of(p));
  } else if (!clean_stop(status)) {
    event(what + " did not stop cleanly: " + death_of(p));
  }
}

// ---- stop ---------------------------------------------------------------------------------------

void Cabin::stop_for_report() {
  // Boards first, so every frame sent is in an agent's count when we ask it.
  for (auto& s : seats_) {
    stop_and_report(*s->board, "seat " + s->plan.seat_id + ": seat-board-sim", milliseconds(3000));
  }
  std::this_thread::sleep_for(milliseconds(300));
  for (auto& s : seats_) {
    if (s->agent->running()) s->final_status = agent_status(*s);
  }
  // The agents stop before the hub, so records still in their outboxes can reach it.
  for (auto& s : seats_) {
    stop_and_report(*s->agent, "seat " + s->plan.seat_id + ": seat-agent", milliseconds(5000));
  }
  if (panel_) stop_and_report(*panel_, "cabin-panel", milliseconds(3000));
  if (hub_down_) event("the hub was down at the end");
  stop_and_report(*hub_, "cabin-hub", milliseconds(5000));
  if (backup_ && !backup_->stop_requested()) {
    stop_and_report(*backup_, "the backup discovery server", milliseconds(3000));
  }
}

void Cabin::stop_all() {
  for (auto& s : seats_) {
    if (s->agent) s->agent->stop(milliseconds(3000));
  }
  for (auto& s : seats_) {
    if (s->board) s->board->stop(milliseconds(3000));
  }
  if (panel_) panel_->stop(milliseconds(3000));
  if (hub_) hub_->stop(milliseconds(5000));
  if (backup_) backup_->stop(milliseconds(3000));
}

ojson Cabin::no_process_left() const {
  std::vector<std::string> left;
  for (pid_t pid : pids_) {
    if (process_alive(pid)) left.push_back(std::to_string(pid));
  }
  return {{"passed", left.empty()},
          {"detail", left.empty() ? "all " + std::to_string(pids_.size()) + " processes stopped"
                                  : "still running: " + join(left)}};
}

}  // namespace cabin_sim::detail
