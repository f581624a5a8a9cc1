#include "cabin_sim/cabin_run.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "cabin_sim/ack_path.hpp"
#include "cabin_sim/board_events.hpp"
#include "cabin_sim/population.hpp"
#include "cabin_sim/process.hpp"
#include "cabin_sim/stats.hpp"
#include "common/files.hpp"
#include "hub_runtime/control_socket.hpp"
#include "storage/cabin_store.hpp"

namespace cabin_sim {
namespace {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

constexpr int kControlTimeoutMs = 5000;
// The board simulators stand in for hardware that has its own processors. At normal priority
// they run niced, so they do not take the CPU from the processes under test (hub, agents). With
// the cabin at a real-time priority they run one above it instead: hardware answers in parallel,
// and a board queued behind 30 agents' reactions would delay the very vent it is to measure.
constexpr int kBoardNiceness = 10;
constexpr double kHubPollMs = 100;   // hub status while nothing is pending
constexpr double kWatchPollMs = 10;  // while a lockout change awaits acknowledgement (the hub
                                     // stamps the acks itself: polling faster only loads it)
constexpr double kProgressEveryMs = 1000;
constexpr double kComplianceMarginMs = 100;  // a run that starts this long after the ack counts

double wall_ms() {
  return std::chrono::duration<double, std::milli>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

// A file that is not there reads as empty: a seat whose process never wrote it.
std::string read_file(const std::string& path) { return common::read_file(path).value_or(""); }

void write_file(const std::string& path, const std::string& text) {
  if (auto error = common::write_file_atomically(path, text)) throw std::runtime_error(*error);
}

Clock::duration ms_duration(double ms) {
  return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double, std::milli>(ms));
}
double ms_since(Clock::time_point t) {
  return std::chrono::duration<double, std::milli>(Clock::now() - t).count();
}

double round1(double v) { return std::round(v * 10.0) / 10.0; }
double round2(double v) { return std::round(v * 100.0) / 100.0; }

ojson summary_json(const std::vector<double>& values) {
  const std::optional<Summary> s = summarize(values);
  if (!s) return nullptr;
  return {{"count", s->count},     {"p50", round2(s->p50)}, {"p99", round2(s->p99)},
          {"max", round2(s->max)}, {"min", round2(s->min)}, {"mean", round2(s->mean)}};
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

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
  std::size_t expected_seats = 0;
  bool initial = false;  // the state the hub was in when the flight started: not a change
};

// A maintenance procedure ordered on seats, to find its records afterwards.
struct Maintenance {
  std::string kind;  // the hub's name: recalibrate, normalize, precondition, zero
  double ordered_wall_ms = 0;
  std::vector<std::string> seats;
};

struct SeatRun {
  SeatPlan plan;
  std::string pty, rig, events, agent_config, agent_socket, status_file, outbox, calibration;
  std::unique_ptr<Process> board, agent;
  int agent_starts = 0;
  bool agent_killed = false;  // killed at some point: its frame count restarted
  bool unplugged = false;     // currently unplugged
  bool was_unplugged = false;
  bool seated = false;
  std::optional<double> sat_down_wall_ms;
  ojson comfort_before, comfort_after;
  std::string reported_passenger;  // from the hub at the last comfort mark
  std::optional<json> final_status;
};

class Cabin {
 public:
  Cabin(const RunOptions& o, const std::atomic<bool>& stop, std::ostream& progress)
      : o_(o), stop_(stop), progress_(progress) {}

  ojson run() {
    prepare();
    ojson report;
    try {
      start();
      fly();
      report = finish();
    } catch (...) {
      stop_all();
      throw;
    }
    return report;
  }

 private:
  // ---- set-up ---------------------------------------------------------------------------------

  void prepare() {
    for (const std::string* bin : {&o_.binaries.cabin_hub, &o_.binaries.seat_agent,
                                   &o_.binaries.seat_board_sim, &o_.binaries.dds_profiles}) {
      if (bin->empty() || ::access(bin->c_str(), R_OK) != 0) {
        throw std::runtime_error("missing: '" + *bin + "' (build the project, or --bin-dir)");
      }
    }
    if (o_.speed <= 0 || !std::isfinite(o_.speed)) throw std::runtime_error("--speed must be > 0");
    plan_ = plan_cabin(o_.seats, o_.seed);
    domain_ = o_.domain >= 0 ? o_.domain : 100 + static_cast<int>(::getpid() % 100);
    if (o_.work_dir.empty()) {
      std::string templ = "/tmp/cabin-sim-XXXXXX";
      if (::mkdtemp(templ.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
      dir_ = templ;
      made_dir_ = true;
    } else {
      dir_ = o_.work_dir;
      std::filesystem::create_directories(dir_);
    }
    db_ = dir_ + "/cabin.db";
    hub_socket_ = dir_ + "/hub.sock";
    hub_config_ = dir_ + "/hub.json";
    // The flight is compressed by speed: the hub's thresholds that are rates or durations of
    // flight (not of the seat's physics or the network) scale with it, so a compressed climb
    // is not taken for a decompression and a compressed cruise still counts as time in auto.
    const json hub = {
        {"depressurization",
         {{"rate_limit_fpm", 2000.0 * o_.speed},
          {"rate_window_ms", std::llround(std::max(1000.0, 10000.0 / o_.speed))}}},
        {"pressure", {{"drift_duration_ms", std::llround(std::max(3000.0, 30000.0 / o_.speed))}}},
        {"profiles", {{"min_auto_s", std::llround(std::max(1.0, 300.0 / o_.speed))}}},
        {"dds", {{"profile", "loopback"}, {"profiles_file", o_.binaries.dds_profiles}}},
        {"control_socket", hub_socket_}};
    write_file(hub_config_, hub.dump(2));
    for (const SeatPlan& p : plan_) {
      auto s = std::make_unique<SeatRun>();
      s->plan = p;
      const std::string stem = dir_ + "/seat-" + p.seat_id;
      s->pty = stem + ".pty";
      s->rig = stem + ".rig";
      s->calibration = stem + ".calibration.json";
      s->events = stem + ".events.jsonl";
      s->agent_config = stem + ".agent.json";
      s->agent_socket = stem + ".sock";
      s->status_file = stem + ".status.json";
      s->outbox = stem + ".outbox.json";
      const json config = {
          {"rate_hz", o_.rate_hz},
          {"controller", {{"mode", "auto"}}},
          {"lockout", {{"source", "hub"}}},
          {"paths", {{"status_file", s->status_file}, {"control_socket", s->agent_socket}}},
          {"cabin",
           {{"domain_id", domain_},
            {"dds_profile", "loopback"},
            {"profiles_file", o_.binaries.dds_profiles},
            {"outbox", s->outbox}}},
          // The technician's rig for the maintenance campaign: the board simulator serves it.
          // Shorter holds than a technician's defaults, so a campaign fits in a test.
          {"maintenance",
           {{"rig_device", s->rig},
            {"calibration_out", s->calibration},
            {"recalibration", {{"settle_ms", 300.0}, {"measure_ms", 300.0}}},
            {"normalization", {{"settle_ms", 500.0}, {"measure_ms", 500.0}}},
            {"preconditioning", {{"cycles", 4}, {"hold_ms", 1000.0}}}}},
          {"logging", {{"format", "json"}}}};
      write_file(s->agent_config, config.dump(2));
      seats_.push_back(std::move(s));
    }
  }

  void start() {
    start_hub();
    for (auto& s : seats_) start_board(*s);
    for (auto& s : seats_) {
      const auto deadline = Clock::now() + std::chrono::seconds(10);
      while (::access(s->pty.c_str(), F_OK) != 0 && Clock::now() < deadline) {
        std::this_thread::sleep_for(milliseconds(10));
      }
      if (::access(s->pty.c_str(), F_OK) != 0) {
        throw std::runtime_error("seat " + s->plan.seat_id +
                                 ": the board simulator made no pty: " + s->board->log_tail(400));
      }
    }
    for (auto& s : seats_) start_agent(*s);
    // Every seat heard by the hub before the flight starts.
    const auto deadline = Clock::now() + std::chrono::duration<double>(o_.startup_timeout_s);
    std::size_t heard = 0;
    while (Clock::now() < deadline && !stop_) {
      for (auto& s : seats_) {
        if (!s->agent->running()) {
          throw std::runtime_error("seat " + s->plan.seat_id +
                                   ": seat-agent exited at start: " + s->agent->log_tail(600));
        }
        if (!s->board->running()) {
          throw std::runtime_error("seat " + s->plan.seat_id +
                                   ": seat-board-sim exited at start: " + s->board->log_tail(600));
        }
      }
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
    startup_s_ = std::chrono::duration<double>(Clock::now() - started_).count();
    for (auto& s : seats_) {
      if (auto u = read_usage(s->agent->pid())) usage_start_[s->agent->pid()] = *u;
      if (auto u = read_usage(s->board->pid())) usage_start_[s->board->pid()] = *u;
    }
    if (auto u = read_usage(hub_->pid())) usage_start_[hub_->pid()] = *u;
    usage_start_at_ = Clock::now();
  }

  void start_hub() {
    hub_ = std::make_unique<Process>(
        std::vector<std::string>{o_.binaries.cabin_hub, "--db", db_, "--domain",
                                 std::to_string(domain_), "--config", hub_config_, "--profiles",
                                 o_.binaries.dds_profiles, "--control-socket", hub_socket_},
        dir_ + "/hub-" + std::to_string(++hub_starts_) + ".log", /*stdin_pipe=*/false,
        cabin_scheduling());
    pids_.push_back(hub_->pid());
    const auto deadline = Clock::now() + std::chrono::seconds(20);
    while (Clock::now() < deadline) {
      if (control(R"({"cmd":"ping"})")) return;
      if (!hub_->running()) break;
      std::this_thread::sleep_for(milliseconds(50));
    }
    throw std::runtime_error("the cabin hub did not answer on " + hub_socket_ + ": " +
                             hub_->log_tail(600));
  }

  // The hub and the agents: what runs on board.
  Scheduling cabin_scheduling() const { return {.fifo_priority = o_.realtime_priority}; }

  Scheduling board_scheduling() const {
    if (o_.realtime_priority > 0) {
      return {.fifo_priority = o_.realtime_priority + 1};
    }
    return {.niceness = kBoardNiceness};
  }

  void start_board(SeatRun& s) {
    char recline[16];
    std::snprintf(recline, sizeof recline, "%.0f", s.plan.recline_deg);
    s.board = std::make_unique<Process>(
        std::vector<std::string>{o_.binaries.seat_board_sim, "--protocol", "v1", "--pty-link",
                                 s.pty, "--rate", std::to_string(o_.rate_hz), "--seed",
                                 std::to_string(s.plan.seed), "--empty", "--recline", recline,
                                 "--events", s.events, "--events-stdin", "--rig-pty", s.rig},
        dir_ + "/seat-" + s.plan.seat_id + ".board.log", /*stdin_pipe=*/true, board_scheduling());
    pids_.push_back(s.board->pid());
  }

  void start_agent(SeatRun& s) {
    s.agent = std::make_unique<Process>(
        std::vector<std::string>{o_.binaries.seat_agent, "--seat-id", s.plan.seat_id, "--device",
                                 s.pty, "--protocol", "v1", "--config", s.agent_config},
        dir_ + "/seat-" + s.plan.seat_id + ".agent-" + std::to_string(++s.agent_starts) + ".log",
        /*stdin_pipe=*/false, cabin_scheduling());
    pids_.push_back(s.agent->pid());
  }

  // ---- talking to the hub and the seats -------------------------------------------------------

  std::optional<json> control(const std::string& request) {
    const cabin_hub::ControlReply r =
        cabin_hub::control_request(hub_socket_, request, kControlTimeoutMs);
    if (r.status != cabin_hub::ControlStatus::kOk) return std::nullopt;
    json answer = json::parse(r.line, nullptr, false);
    if (!answer.is_object()) return std::nullopt;
    return answer;
  }

  // A command the scenario gives the hub; a refusal is an event in the report.
  std::optional<json> hub_command(json request, const std::string& what) {
    request["actor"] = "cabin-sim";
    const std::optional<json> answer = control(request.dump());
    if (!answer) {
      event(what + ": the hub did not answer");
      return std::nullopt;
    }
    if (!answer->value("ok", false)) {
      event(what + ": refused: " + answer->value("message", answer->dump()));
      return std::nullopt;
    }
    return (*answer)["result"];
  }

  std::optional<json> hub_status() {
    if (hub_down_) return std::nullopt;
    std::optional<json> answer = control(R"({"cmd":"status"})");
    if (!answer || !answer->value("ok", false)) return std::nullopt;
    return (*answer)["result"];
  }

  std::optional<json> agent_status(const SeatRun& s) {
    const cabin_hub::ControlReply r =
        cabin_hub::control_request(s.agent_socket, R"({"cmd":"status"})", 2000);
    if (r.status != cabin_hub::ControlStatus::kOk) return std::nullopt;
    json answer = json::parse(r.line, nullptr, false);
    if (!answer.is_object() || !answer.value("ok", false)) return std::nullopt;
    return answer["status"];
  }

  void board_event(SeatRun& s, const std::string& line_text) {
    if (!s.board->write_line(line_text)) {
      event("seat " + s.plan.seat_id + ": the board simulator did not take '" + line_text + "'");
    }
  }

  // ---- the flight -----------------------------------------------------------------------------

  double flight_s() const {
    return std::chrono::duration<double>(Clock::now() - t0_).count() * o_.speed;
  }

  void event(const std::string& what) {
    events_.push_back({{"t_s", round1(flight_s())}, {"wall_s", round2(wall_s())}, {"what", what}});
    if (o_.progress) progress_ << "\n  " << what << std::flush;
  }

  // A progress line outside the flight (start-up), at most once a second.
  void line(const std::string& text) {
    if (!o_.progress) return;
    const auto now = Clock::now();
    if (std::chrono::duration<double, std::milli>(now - last_progress_).count() <
        kProgressEveryMs) {
      return;
    }
    last_progress_ = now;
    progress_ << "\n" << text << std::flush;
  }

  double wall_s() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

  void fly() {
    t0_ = Clock::now();
    event("flight starts: " + std::to_string(seats_.size()) + " seats, speed " +
          std::to_string(o_.speed).substr(0, 5) + "x, scenario " + o_.scenario_name);
    for (const CabinAction& a : o_.scenario.actions) {
      wait_until(t0_ + std::chrono::duration_cast<Clock::duration>(
                           std::chrono::duration<double>(a.t_s / o_.speed)));
      if (stop_) break;
      if (a.name == "end") break;
      try {
        execute(a);
      } catch (const std::exception& error) {
        event(o_.scenario.origin + ":" + std::to_string(a.line) + ": " + error.what());
        errors_.push_back(o_.scenario.origin + ":" + std::to_string(a.line) + ": " + error.what());
      }
    }
    // Seat moves still scheduled (a deboarding near the end) and the last lockout's compliance.
    const auto drain = Clock::now() + std::chrono::seconds(5);
    wait_until(timed_.empty() ? Clock::now() : std::min(drain, timed_.rbegin()->first));
    if (stop_) event("stopped by a signal: stopping the cabin");
  }

  void wait_until(Clock::time_point deadline) {
    while (!stop_) {
      run_timed();
      poll();
      const auto now = Clock::now();
      if (now >= deadline) return;
      const double poll_ms = watch_pending() ? kWatchPollMs : 20.0;
      std::this_thread::sleep_for(std::min<Clock::duration>(deadline - now, ms_duration(poll_ms)));
    }
  }

  void run_timed() {
    while (!timed_.empty() && timed_.begin()->first <= Clock::now() && !stop_) {
      auto f = std::move(timed_.begin()->second);
      timed_.erase(timed_.begin());
      f();
    }
  }

  void at(Clock::time_point when, std::function<void()> f) { timed_.emplace(when, std::move(f)); }

  std::vector<int> seats_of(const CabinAction& a) const {
    return select_seats(plan_, a.text("seat", "all"));
  }

  void execute(const CabinAction& a) {
    const std::string where = "line " + std::to_string(a.line);
    if (a.name == "board" || a.name == "deboard") {
      const double over_wall_s = a.number("over_s", 0) / o_.speed;
      const auto now = Clock::now();
      for (std::size_t i = 0; i < seats_.size(); ++i) {
        SeatRun* s = seats_[i].get();
        const auto when =
            now + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                      over_wall_s * static_cast<double>(i) / static_cast<double>(seats_.size())));
        if (a.name == "board") {
          at(when, [this, s] { sit_down(*s); });
        } else {
          at(when, [this, s] {
            board_event(*s, "leave");
            s->seated = false;
          });
        }
      }
      event(a.name + " over " + std::to_string(static_cast<int>(a.number("over_s", 0))) +
            " flight s");
    } else if (a.name == "phase") {
      pending_cause_ = "phase " + a.arg;
      if (auto r = hub_command({{"cmd", "phase"}, {"phase", a.arg}}, "phase " + a.arg)) {
        event("phase " + r->value("from", std::string("?")) + " -> " + a.arg);
      }
    } else if (a.name == "lockout") {
      json request = {{"cmd", "lockout"}, {"on", a.arg == "on"}};
      if (a.arg == "on") request["reason"] = a.text("reason", "crew");
      pending_cause_ = "lockout " + a.arg + (a.arg == "on" ? " " + a.text("reason", "crew") : "");
      if (hub_command(request, pending_cause_)) event(pending_cause_);
    } else if (a.name == "flight") {
      char text[200];
      std::snprintf(text, sizeof text,
                    "flight ground_s=0 cruise_kpa=%.3f climb_fpm=%.1f cruise_s=%.3f "
                    "descent_fpm=%.1f",
                    a.number("cruise_kpa", 77.9), a.number("climb_fpm", 500) * o_.speed,
                    a.number("cruise_s", 1800) / o_.speed, a.number("descent_fpm", 300) * o_.speed);
      for (auto& s : seats_) board_event(*s, text);
      event("cabin pressure: climb to " +
            std::to_string(a.number("cruise_kpa", 77.9)).substr(0, 4) + " kPa, cruise, descent");
    } else if (a.name == "decompression") {
      char text[120];
      std::snprintf(text, sizeof text, "rapid_decompression final_kpa=%.2f tau_s=%.2f",
                    a.number("final_kpa", 18.8), a.number("tau_s", 3));
      decompression_wall_ms_ = wall_ms();
      for (auto& s : seats_) board_event(*s, text);
      event("rapid decompression");
    } else if (a.name == "cabin_sensor_drift") {
      char text[80];
      std::snprintf(text, sizeof text, "cabin_sensor_drift kpa_per_min=%.3f",
                    a.number("kpa_per_min", 0.5) * o_.speed);
      for (int i : seats_of(a)) {
        board_event(*seats_[static_cast<std::size_t>(i)], text);
        drifting_seats_.insert(seats_[static_cast<std::size_t>(i)]->plan.seat_id);
        event("seat " + seats_[static_cast<std::size_t>(i)]->plan.seat_id +
              ": cabin-pressure sensor starts drifting");
      }
    } else if (a.name == "supply_volts") {
      char text[64];
      std::snprintf(text, sizeof text, "supply_volts volts=%.2f", a.number("volts", 19));
      for (int i : seats_of(a)) {
        board_event(*seats_[static_cast<std::size_t>(i)], text);
        event("seat " + seats_[static_cast<std::size_t>(i)]->plan.seat_id + ": supply " + text);
      }
    } else if (a.name == "unplug" || a.name == "replug") {
      for (int i : seats_of(a)) {
        SeatRun& s = *seats_[static_cast<std::size_t>(i)];
        s.board->signal(a.name == "unplug" ? SIGUSR1 : SIGUSR2);
        s.unplugged = a.name == "unplug";
        s.was_unplugged = s.was_unplugged || s.unplugged;
        event("seat " + s.plan.seat_id + ": board " +
              (a.name == "unplug" ? "unplugged" : "plugged back in"));
      }
    } else if (a.name == "kill_agent") {
      for (int i : seats_of(a)) {
        SeatRun& s = *seats_[static_cast<std::size_t>(i)];
        s.agent->signal(SIGKILL);
        s.agent->stop(milliseconds(2000));
        s.agent_killed = true;
        event("seat " + s.plan.seat_id + ": seat-agent killed (SIGKILL)");
      }
    } else if (a.name == "start_agent") {
      for (int i : seats_of(a)) {
        SeatRun& s = *seats_[static_cast<std::size_t>(i)];
        if (s.agent->running()) continue;
        start_agent(s);
        event("seat " + s.plan.seat_id + ": seat-agent restarted");
      }
    } else if (a.name == "kill_hub") {
      hub_->signal(SIGKILL);
      hub_->stop(milliseconds(2000));
      hub_down_ = true;
      event("cabin-hub killed (SIGKILL)");
    } else if (a.name == "start_hub") {
      start_hub();
      hub_down_ = false;
      event("cabin-hub restarted on the same database");
    } else if (a.name == "reset") {
      for (int i : seats_of(a)) {
        const std::string id = seats_[static_cast<std::size_t>(i)]->plan.seat_id;
        if (hub_command({{"cmd", "reset"}, {"seat", id}}, "reset " + id)) {
          event("seat " + id + ": reset of latched faults sent");
        }
      }
    } else if (a.name == "reset_depressurization") {
      if (hub_command({{"cmd", "reset_depressurization"}}, "reset depressurization")) {
        event("depressurization alarm reset");
      }
    } else if (a.name == "maintain") {
      Maintenance m{a.arg, wall_ms(), {}};
      for (int i : seats_of(a)) {
        const std::string id = seats_[static_cast<std::size_t>(i)]->plan.seat_id;
        if (hub_command({{"cmd", "maintain"}, {"seat", id}, {"kind", a.arg}},
                        "maintain " + id + " " + a.arg)) {
          m.seats.push_back(id);
        }
      }
      event("maintenance '" + a.arg + "' started on " + std::to_string(m.seats.size()) + " seats");
      maintenance_.push_back(std::move(m));
      if (a.has("timeout_s")) wait_for_records(maintenance_.back(), a.number("timeout_s", 60));
    } else if (a.name == "comfort") {
      comfort_mark(a.arg == "before");
    } else if (a.name == "toggle_lockouts") {
      toggle_lockouts(static_cast<int>(a.number("count", 100)), a.number("gap_ms", 100));
    } else {
      throw std::runtime_error("action '" + a.name + "' is not implemented (" + where + ")");
    }
  }

  // Holds the flight until every seat ordered has a record of the procedure in the hub's
  // database, or the timeout (wall seconds).
  void wait_for_records(const Maintenance& m, double timeout_s) {
    const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                             std::chrono::duration<double>(timeout_s));
    std::size_t done = 0;
    while (Clock::now() < deadline && !stop_) {
      done = 0;
      if (auto store = storage::CabinStore::open(db_)) {
        if (auto history = store->history({})) {
          for (const std::string& seat : m.seats) done += record_of(*history, m, seat) ? 1 : 0;
        }
      }
      if (done >= m.seats.size()) break;
      wait_until(Clock::now() + std::chrono::seconds(1));
    }
    event("maintenance '" + m.kind + "': " + std::to_string(done) + " of " +
          std::to_string(m.seats.size()) + " records stored");
  }

  void sit_down(SeatRun& s) {
    char text[160];
    std::snprintf(text, sizeof text, "sit_down passenger=%s posture=%s recline_deg=%.0f",
                  s.plan.passenger.c_str(), s.plan.posture.c_str(), s.plan.recline_deg);
    board_event(s, text);
    s.seated = true;
    s.sat_down_wall_ms = wall_ms();
    hub_command({{"cmd", "assign"}, {"seat", s.plan.seat_id}, {"passenger", s.plan.passenger_id}},
                "assign " + s.plan.seat_id);
  }

  void comfort_mark(bool before) {
    const std::optional<json> hub = hub_status();
    std::map<std::string, std::string> reported;
    if (hub) {
      for (const json& seat : (*hub)["seats"]) {
        reported[seat.value("seat", "")] = seat.value("passenger", "");
      }
    }
    int measured = 0;
    for (auto& s : seats_) {
      ojson c = {{"flight_s", round1(flight_s())}};
      if (auto st = agent_status(*s)) {
        c["brd_pct"] = (*st)["metrics"].value("brd_percent", 0.0);
        c["peak_kpa"] = (*st)["metrics"].value("peak_kpa", 0.0);
        c["contact_area_m2"] = (*st)["metrics"].value("contact_area_m2", 0.0);
        c["air_spring_kpa"] = (*st)["pneumatics"]["gauge_kpa"];
        c["mode"] = (*st)["control"].value("mode", "");
        c["safety"] = (*st)["safety"].value("state", "");
        ++measured;
      }
      const BoardTimeline t = BoardTimeline::parse(read_file(s->events));
      if (auto truth = t.truth_at(wall_ms())) c["true_brd_pct"] = round2(truth->brd_pct);
      s->reported_passenger = reported[s->plan.seat_id];
      (before ? s->comfort_before : s->comfort_after) = c;
    }
    event(std::string("comfort ") + (before ? "before" : "after") + ": " +
          std::to_string(measured) + " seats measured");
  }

  // Where the machine's CPU goes while a toggle is acknowledged: each cabin process's threads by
  // kind, read just before the request and again once cabin-sim has seen every seat acknowledge.
  struct ToggleCpu {
    double window_ms = 0;
    double agents_loop_ms = 0, agents_dds_ms = 0, hub_loop_ms = 0, hub_dds_ms = 0;
    double boards_ms = 0, cabin_sim_ms = 0;
    double total_ms() const {
      return agents_loop_ms + agents_dds_ms + hub_loop_ms + hub_dds_ms + boards_ms + cabin_sim_ms;
    }
    ToggleCpu operator-(const ToggleCpu& o) const {
      return {0,
              agents_loop_ms - o.agents_loop_ms,
              agents_dds_ms - o.agents_dds_ms,
              hub_loop_ms - o.hub_loop_ms,
              hub_dds_ms - o.hub_dds_ms,
              boards_ms - o.boards_ms,
              cabin_sim_ms - o.cabin_sim_ms};
    }
  };
  struct CabinClocks {
    std::vector<std::unique_ptr<ThreadCpuClock>> agents, boards;
    std::unique_ptr<ThreadCpuClock> hub, self;
    ToggleCpu read() const {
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
  };
  CabinClocks open_clocks() {
    CabinClocks c;
    for (const auto& s : seats_) {
      if (s->agent && s->agent->running())
        c.agents.push_back(std::make_unique<ThreadCpuClock>(s->agent->pid()));
      if (s->board && s->board->running())
        c.boards.push_back(std::make_unique<ThreadCpuClock>(s->board->pid()));
    }
    if (hub_ && !hub_down_) c.hub = std::make_unique<ThreadCpuClock>(hub_->pid());
    c.self = std::make_unique<ThreadCpuClock>(::getpid());
    return c;
  }

  ojson toggle_cpu_json() const {
    if (toggle_cpu_.empty()) return nullptr;
    const double cores = static_cast<double>(std::max(1L, ::sysconf(_SC_NPROCESSORS_ONLN)));
    // A kind's CPU in the toggle's window, and in the quiet window scaled to the same length.
    const auto kind = [&](auto of) {
      std::vector<double> toggle, quiet;
      for (const auto& [t, q] : toggle_cpu_) {
        toggle.push_back(of(t));
        quiet.push_back(q.window_ms > 0 ? of(q) * t.window_ms / q.window_ms : 0.0);
      }
      return ojson{{"toggle", summary_json(toggle)}, {"quiet", summary_json(quiet)}};
    };
    std::vector<double> window, busy_toggle, busy_quiet;
    for (const auto& [t, q] : toggle_cpu_) {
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

  // The system benchmark: lockout on, off, on, ... each waited for until every seat has
  // acknowledged it, then a short gap.
  void toggle_lockouts(int count, double gap_ms) {
    event("lockout benchmark: " + std::to_string(count) + " toggles");
    CabinClocks clocks = open_clocks();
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
      const auto deadline = sent + ms_duration(o_.ack_bound_ms * 3);
      while (Clock::now() < deadline && !stop_) {
        poll(/*force=*/true);
        if (!watches_.empty() && watches_.back().bench && watches_.back().all_acked_ms) break;
        std::this_thread::sleep_for(milliseconds(static_cast<int>(kWatchPollMs)));
      }
      ++done;
      const auto gap_end = Clock::now() + ms_duration(gap_ms);
      if (!watches_.empty() && watches_.back().bench && watches_.back().all_acked_ms) {
        ToggleCpu toggle = clocks.read() - before;
        toggle.window_ms = ms_since(sent);
        // The same length of quiet in the middle of the gap: what the cabin uses anyway.
        std::this_thread::sleep_for(ms_duration(std::max(0.0, (gap_ms - toggle.window_ms) / 2)));
        const ToggleCpu quiet_start = clocks.read();
        const auto quiet_from = Clock::now();
        std::this_thread::sleep_until(quiet_from + ms_duration(toggle.window_ms));
        ToggleCpu quiet = clocks.read() - quiet_start;
        quiet.window_ms = ms_since(quiet_from);
        toggle_cpu_.push_back({toggle, quiet});
      }
      wait_until(gap_end);
    }
    pending_bench_ = false;
    event("lockout benchmark: " + std::to_string(done) + " toggles done");
  }

  bool watch_pending() const {
    return !watches_.empty() && !watches_.back().all_acked_ms && !watches_.back().ended_wall_ms;
  }

  std::size_t live_seats() {
    std::size_t n = 0;
    for (const auto& s : seats_) n += s->agent && s->agent->running() ? 1 : 0;
    return n;
  }

  void poll(bool force = false) {
    const auto now = Clock::now();
    const double since_ms = std::chrono::duration<double, std::milli>(now - last_poll_).count();
    if (!force && since_ms < (watch_pending() ? kWatchPollMs : kHubPollMs)) return;
    last_poll_ = now;
    const std::optional<json> st = hub_status();
    if (st) {
      last_hub_ = *st;
      track_lockout(*st);
    }
    if (o_.progress && std::chrono::duration<double, std::milli>(now - last_progress_).count() >=
                           kProgressEveryMs) {
      last_progress_ = now;
      show_progress(st);
    }
  }

  void track_lockout(const json& st) {
    const json& l = st["lockout"];
    const std::uint32_t seq = l.value("seq", 0U);
    const double wall = wall_ms();
    if (watches_.empty() || seq != watches_.back().seq) {
      if (!watches_.empty() && watches_.back().seq > seq) {
        // A restarted hub continues from the largest seq the seats acknowledged; an older seq
        // would mean it went back. Recorded, not tracked.
        event("the hub's lockout seq went back from " + std::to_string(watches_.back().seq) +
              " to " + std::to_string(seq));
      }
      LockoutWatch w;
      w.initial = watches_.empty();
      w.seq = seq;
      w.active = l.value("active", false);
      w.reason = l.value("reason", "");
      w.cause = pending_cause_.empty() ? "hub (" + w.reason + ")" : pending_cause_;
      w.bench = pending_bench_;
      pending_cause_.clear();
      w.issued_wall_ms = l.value("since_ms", wall);
      // The previous change ended when the hub made this one (not when we noticed it).
      if (!watches_.empty() && !watches_.back().ended_wall_ms) {
        watches_.back().ended_wall_ms = w.issued_wall_ms;
      }
      w.expected_seats = live_seats();
      watches_.push_back(std::move(w));
    }
    LockoutWatch& w = watches_.back();
    if (w.ended_wall_ms) return;
    for (const json& seat : st["seats"]) {
      const std::string id = seat.value("seat", "");
      if (seat.value("acknowledged", false) && seat.contains("ack_latency_ms") &&
          !w.seat_ack_ms.contains(id)) {
        w.seat_ack_ms[id] = seat["ack_latency_ms"].get<double>();
      }
      if (w.active && seat.value("compliant", false) && !w.seat_compliant_ms.contains(id)) {
        w.seat_compliant_ms[id] = wall - w.issued_wall_ms;
      }
    }
    if (!w.all_acked_ms && w.seat_ack_ms.size() >= w.expected_seats && w.expected_seats > 0) {
      double slowest = 0;
      for (const auto& [id, ms] : w.seat_ack_ms) slowest = std::max(slowest, ms);
      w.all_acked_ms = slowest;
    }
    if (w.active && !w.all_compliant_ms && w.seat_compliant_ms.size() >= w.expected_seats &&
        w.expected_seats > 0) {
      w.all_compliant_ms = wall - w.issued_wall_ms;
    }
  }

  void show_progress(const std::optional<json>& st) {
    char text[256];
    if (!st) {
      std::snprintf(text, sizeof text, "[%6.1f s | flight %6.0f s] hub not answering", wall_s(),
                    flight_s());
    } else {
      int heard = 0, auto_mode = 0, compliant = 0;
      for (const json& seat : (*st)["seats"]) {
        heard += seat.value("heard", false) && !seat.value("silent", true) ? 1 : 0;
        auto_mode += seat.value("mode", "") == "auto" ? 1 : 0;
        compliant += seat.value("compliant", false) ? 1 : 0;
      }
      const json& l = (*st)["lockout"];
      const json& c = (*st)["cabin"];
      std::snprintf(text, sizeof text,
                    "[%6.1f s | flight %6.0f s] %-10s lockout %-10s | %2d heard, %2d auto, %2d "
                    "compliant | cabin %5.1f kPa %6.0f ft%s",
                    wall_s(), flight_s(), st->value("phase", "?").c_str(),
                    l.value("active", false) ? l.value("reason", "?").c_str() : "off", heard,
                    auto_mode, compliant, c.value("pressure_kpa", 0.0), c.value("altitude_ft", 0.0),
                    c.value("depressurized", false) ? " DEPRESSURIZED" : "");
    }
    progress_ << "\n" << text << std::flush;
  }

  // ---- the end --------------------------------------------------------------------------------

  void stop_all() {
    for (auto& s : seats_) {
      if (s->agent) s->agent->stop(milliseconds(3000));
    }
    for (auto& s : seats_) {
      if (s->board) s->board->stop(milliseconds(3000));
    }
    if (hub_) hub_->stop(milliseconds(5000));
  }

  ojson finish() {
    // Resources in steady state, over the flight.
    ojson resources = measure_resources();
    // Boards first, so every frame sent is in an agent's count when we ask it.
    for (auto& s : seats_) s->board->stop(milliseconds(3000));
    std::this_thread::sleep_for(milliseconds(300));
    for (auto& s : seats_) {
      if (s->agent->running()) s->final_status = agent_status(*s);
    }
    // Records still in the seats' outboxes, before the agents stop.
    for (auto& s : seats_) s->agent->stop(milliseconds(5000));
    if (hub_down_) {
      event("the hub was down at the end");
    }
    hub_->stop(milliseconds(5000));
    std::vector<std::string> left;
    for (pid_t pid : pids_) {
      if (process_alive(pid)) left.push_back(std::to_string(pid));
    }
    ojson report = build_report(std::move(resources));
    report["checks"]["no_process_left"] = {
        {"passed", left.empty()},
        {"detail", left.empty() ? "all " + std::to_string(pids_.size()) + " processes stopped"
                                : "still running: " + join(left)}};
    bool all = true;
    for (const auto& [name, check] : report["checks"].items())
      all = all && check.value("passed", false);
    report["passed"] = all && errors_.empty();
    report["work_dir"] = dir_;
    if (made_dir_ && !o_.keep_work_dir && all) {
      std::error_code ignored;
      std::filesystem::remove_all(dir_, ignored);
      report["work_dir"] = nullptr;
    }
    return report;
  }

  static std::string join(const std::vector<std::string>& items) {
    std::string out;
    for (const std::string& i : items) out += (out.empty() ? "" : ", ") + i;
    return out;
  }

  ojson measure_resources() {
    const double window_s = std::chrono::duration<double>(Clock::now() - usage_start_at_).count();
    const auto cpu_pct = [&](pid_t pid, const Usage& now) -> std::optional<double> {
      const auto it = usage_start_.find(pid);
      if (it == usage_start_.end() || window_s <= 0) return std::nullopt;
      return 100.0 * (now.cpu_s - it->second.cpu_s) / window_s;
    };
    std::vector<double> agent_cpu, agent_rss, agent_pss, board_cpu, board_pss;
    double cabin_cpu = 0, cabin_rss = 0, cabin_pss = 0, boards_cpu = 0;
    for (auto& s : seats_) {
      if (s->agent->running()) {
        if (auto u = read_usage(s->agent->pid())) {
          agent_rss.push_back(u->rss_mb);
          agent_pss.push_back(u->pss_mb);
          cabin_rss += u->rss_mb;
          cabin_pss += u->pss_mb;
          if (auto c = cpu_pct(s->agent->pid(), *u)) {
            agent_cpu.push_back(*c);
            cabin_cpu += *c;
          }
        }
      }
      if (auto u = read_usage(s->board->pid())) {
        board_pss.push_back(u->pss_mb);
        if (auto c = cpu_pct(s->board->pid(), *u)) {
          board_cpu.push_back(*c);
          boards_cpu += *c;
        }
      }
    }
    ojson hub = nullptr;
    if (!hub_down_) {
      if (auto u = read_usage(hub_->pid())) {
        const std::optional<double> c = cpu_pct(hub_->pid(), *u);
        hub = {{"cpu_pct", c ? ojson(round2(*c)) : ojson(nullptr)},
               {"rss_mb", round2(u->rss_mb)},
               {"pss_mb", round2(u->pss_mb)}};
        cabin_rss += u->rss_mb;
        cabin_pss += u->pss_mb;
        if (c) cabin_cpu += *c;
      }
    }
    return {{"window_s", round1(window_s)},
            {"agent",
             {{"cpu_pct", summary_json(agent_cpu)},
              {"rss_mb", summary_json(agent_rss)},
              {"pss_mb", summary_json(agent_pss)}}},
            {"hub", hub},
            {"cabin",
             {{"cpu_pct_of_one_core", round2(cabin_cpu)},
              {"rss_mb", round2(cabin_rss)},
              {"pss_mb", round2(cabin_pss)},
              {"what", "hub + seat agents (the processes that run on board)"}}},
            {"board_simulators",
             {{"cpu_pct_total", round2(boards_cpu)},
              {"cpu_pct", summary_json(board_cpu)},
              {"pss_mb", summary_json(board_pss)}}},
            {"scheduling", scheduling_json()}};
  }

  // What the kernel says the processes run at, read while they still run: a refused real-time
  // priority is said, not assumed.
  ojson scheduling_json() {
    const auto count_fifo = [](const std::vector<pid_t>& pids) {
      int n = 0;
      for (pid_t pid : pids) {
        if (auto p = fifo_priority_of(pid); p && *p > 0) ++n;
      }
      return n;
    };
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

  ojson build_report(ojson resources) {
    ojson checks = ojson::object();
    // Lockouts.
    std::vector<double> ack_all, ack_seat, compliance_all;
    ojson lockouts = ojson::array();
    std::set<std::string> noncompliant;
    int unacked = 0;
    int scenario_lockouts = 0;
    int judged_lockouts = 0;
    std::vector<double> bench_all, bench_on, bench_off;
    int bench_unacked = 0;
    const auto timings = ack_timings();
    AckParts path_all, path_bench, path_bench_slowest;
    for (const LockoutWatch& w : watches_) {
      if (w.initial) continue;
      add_ack_parts(w, timings, path_all, w.bench ? &path_bench : nullptr,
                    w.bench ? &path_bench_slowest : nullptr);
      if (w.bench) {
        if (w.all_acked_ms) {
          bench_all.push_back(*w.all_acked_ms);
          (w.active ? bench_on : bench_off).push_back(*w.all_acked_ms);
        } else {
          ++bench_unacked;
        }
      }
      if (w.all_acked_ms) ack_all.push_back(*w.all_acked_ms);
      for (const auto& [id, ms] : w.seat_ack_ms) ack_seat.push_back(ms);
      const bool acked_in_bound = w.all_acked_ms && *w.all_acked_ms <= o_.ack_bound_ms;
      if (!acked_in_bound && w.expected_seats > 0) ++unacked;
      if (w.active && !w.bench) {
        ++scenario_lockouts;
        if (w.all_compliant_ms) compliance_all.push_back(*w.all_compliant_ms);
        const double lasted_ms =
            (w.ended_wall_ms ? *w.ended_wall_ms : wall_ms()) - w.issued_wall_ms;
        // Judged when it lasted the bound, or when every seat got there before it ended.
        if (lasted_ms >= o_.compliance_bound_s * 1000.0 || w.all_compliant_ms) {
          ++judged_lockouts;
          for (const auto& s : seats_) {
            const auto it = w.seat_compliant_ms.find(s->plan.seat_id);
            if (it == w.seat_compliant_ms.end() || it->second > o_.compliance_bound_s * 1000.0) {
              if (!s->agent_killed) noncompliant.insert(s->plan.seat_id);
            }
          }
        }
      }
      if (!w.bench) {
        lockouts.push_back(
            {{"seq", w.seq},
             {"active", w.active},
             {"reason", w.reason},
             {"cause", w.cause},
             {"seats", w.expected_seats},
             {"all_acked_ms", w.all_acked_ms ? ojson(*w.all_acked_ms) : ojson(nullptr)},
             {"all_compliant_ms",
              w.all_compliant_ms ? ojson(std::round(*w.all_compliant_ms)) : ojson(nullptr)}});
      }
    }
    checks["lockouts_acknowledged"] = {
        {"passed", unacked == 0},
        {"detail", std::to_string(unacked) +
                       " lockout changes not acknowledged by every seat within " +
                       std::to_string(static_cast<int>(o_.ack_bound_ms)) + " ms"}};
    checks["lockouts_compliant"] = {
        {"passed", noncompliant.empty()},
        {"detail",
         noncompliant.empty()
             ? "every seat compliant within " +
                   std::to_string(static_cast<int>(o_.compliance_bound_s)) + " s in " +
                   std::to_string(judged_lockouts) + " of " + std::to_string(scenario_lockouts) +
                   " lockouts (the others ended sooner)"
             : "not compliant in time: " +
                   join(std::vector<std::string>(noncompliant.begin(), noncompliant.end()))},
        {"judged_lockouts", judged_lockouts}};

    // Per seat: board truth, compressor in lockouts, venting, frames, comfort.
    ojson per_seat = ojson::array();
    std::vector<double> vent, reductions, measured_reductions;
    VentParts vent_parts;
    std::vector<std::string> compressor_violations, not_vented, lost_frames, wrong_passenger;
    std::uint64_t sent = 0, sent_to_agent = 0, processed = 0, dropped = 0, seq_gaps = 0;
    double max_gauge_rise = 0;
    bool frames_comparable = true;
    for (const auto& s : seats_) {
      const SeatPlan& p = s->plan;
      const BoardTimeline t = BoardTimeline::parse(read_file(s->events));
      ojson seat = {{"seat", p.seat_id},
                    {"passenger", p.passenger},
                    {"passenger_id", p.passenger_id},
                    {"recline_deg", p.recline_deg},
                    {"posture", p.posture}};
      // No compressor inside a lockout, from each seat's acknowledgement to the lockout's end.
      int runs = 0;
      double gauge_rise = 0;  // the largest rise of a true air-spring gauge inside a lockout
      ojson violations = ojson::array();
      for (const LockoutWatch& w : watches_) {
        if (!w.active || w.initial) continue;
        const auto ack = w.seat_ack_ms.find(p.seat_id);
        const double from = w.issued_wall_ms +
                            (ack != w.seat_ack_ms.end() ? ack->second : o_.ack_bound_ms) +
                            kComplianceMarginMs;
        const double to = w.ended_wall_ms ? *w.ended_wall_ms : wall_ms();
        if (to <= from) continue;
        gauge_rise = std::max(gauge_rise, t.max_gauge_rise_kpa(from, to));
        for (double run : t.compressor_runs(from, to)) {
          ++runs;
          if (violations.size() < 5) {
            violations.push_back({{"lockout_seq", w.seq},
                                  {"ms_after_lockout", round1(run - w.issued_wall_ms)},
                                  {"ms_before_lockout_end", round1(to - run)}});
          }
        }
      }
      seat["compressor_runs_in_lockout"] = runs;
      seat["gauge_rise_in_lockout_kpa"] = round2(gauge_rise);
      max_gauge_rise = std::max(max_gauge_rise, gauge_rise);
      if (runs > 0) seat["compressor_runs"] = violations;
      if (runs > 0) compressor_violations.push_back(p.seat_id);
      // Venting after the true cabin pressure crossed 55.2 kPa.
      if (!t.crossings.empty()) {
        const double crossing = t.crossings.front();
        const std::optional<double> v = t.vent_latency_ms(crossing);
        seat["vent_ms"] = v ? ojson(round1(*v)) : ojson(nullptr);
        if (v) {
          vent.push_back(*v);
        } else {
          not_vented.push_back(p.seat_id);
        }
        // Where it went, for a vent that came after the crossing (docs/cabin-sim.md).
        if (v && *v > 0) {
          if (const std::optional<VentTiming> a = vent_timing(*s, crossing)) {
            const VentSplit split = split_vent(crossing, crossing + *v, *a);
            vent_parts.add(split);
            seat["vent_path_ms"] = {{"crossing_to_frame", round2(split.crossing_to_frame_ms)},
                                    {"in_agent", round2(split.in_agent_ms)},
                                    {"command_to_board", round2(split.command_to_board_ms)}};
          }
        }
      }
      // Frames: what the board sent since the agent first answered, against what it processed.
      const std::uint64_t board_sent = t.final_frames_sent.value_or(0);
      const std::uint64_t board_to_agent = t.final_frames_sent_commanded.value_or(0);
      sent += board_sent;
      sent_to_agent += board_to_agent;
      ojson frames = {{"sent", board_sent}, {"sent_since_agent_answered", board_to_agent}};
      if (s->final_status) {
        const json& f = *s->final_status;
        const std::uint64_t done = f["frames"].value("processed", std::uint64_t{0});
        const std::uint64_t drop = f["decoder"].value("dropped_total", std::uint64_t{0});
        const std::uint64_t gaps = f["decoder"].value("lost_frames", std::uint64_t{0});
        frames["processed"] = done;
        frames["dropped"] = drop;
        frames["sequence_gaps"] = gaps;
        processed += done;
        dropped += drop;
        seq_gaps += gaps;
        const bool comparable = !s->agent_killed && !s->was_unplugged;
        frames["comparable"] = comparable;
        if (comparable) {
          // One frame at the start is ambiguous: the board counts from the first command it
          // applied, and the frame written while that command was on its way may or may not
          // be one the agent read. Anything beyond that one is lost.
          const std::int64_t missing =
              static_cast<std::int64_t>(board_to_agent) - 1 - static_cast<std::int64_t>(done);
          frames["lost"] = std::max<std::int64_t>(0, missing) + static_cast<std::int64_t>(gaps);
          if (missing > 0 || gaps > 0 || drop > 0) lost_frames.push_back(p.seat_id);
        } else {
          frames_comparable = false;
        }
      }
      seat["frames"] = frames;
      // Comfort.
      seat["before"] = s->comfort_before;
      seat["after"] = s->comfort_after;
      const auto reduction = [](const ojson& b, const ojson& a,
                                const char* key) -> std::optional<double> {
        if (!b.is_object() || !a.is_object() || !b.contains(key) || !a.contains(key))
          return std::nullopt;
        const double before = b[key].get<double>();
        const double after = a[key].get<double>();
        if (before <= 0) return std::nullopt;
        return 100.0 * (before - after) / before;
      };
      if (auto r = reduction(s->comfort_before, s->comfort_after, "true_brd_pct")) {
        seat["brd_reduction_pct"] = round1(*r);
        reductions.push_back(*r);
      }
      if (auto r = reduction(s->comfort_before, s->comfort_after, "brd_pct")) {
        seat["measured_brd_reduction_pct"] = round1(*r);
        measured_reductions.push_back(*r);
      }
      if (s->comfort_after.is_object() && s->reported_passenger != p.passenger_id) {
        wrong_passenger.push_back(p.seat_id + " reports '" + s->reported_passenger + "'");
      }
      seat["agent_starts"] = s->agent_starts;
      seat["safety"] = safety_transitions(*s);
      per_seat.push_back(std::move(seat));
    }
    checks["no_compressor_in_lockout"] = {
        {"passed", compressor_violations.empty()},
        {"detail", compressor_violations.empty()
                       ? "no compressor run after a seat acknowledged a lockout, until its end"
                       : "compressor ran in a lockout: " + join(compressor_violations)},
        // The compressor is the only source of air, so no run means no inflation; the true
        // gauge can still rise a little as the cabin climbs around closed air-springs.
        {"max_gauge_rise_kpa", round2(max_gauge_rise)}};
    if (decompression_wall_ms_) {
      checks["vented_after_decompression"] = {
          {"passed", not_vented.empty() && vent.size() == seats_.size()},
          {"detail", not_vented.empty() ? std::to_string(vent.size()) + " seats vented"
                                        : "not vented: " + join(not_vented)}};
    }
    if (o_.scenario.contains("comfort")) {
      checks["profiles_applied"] = {
          {"passed", wrong_passenger.empty()},
          {"detail", wrong_passenger.empty() ? "every seat reports its assigned passenger"
                                             : join(wrong_passenger)}};
    }
    if (frames_comparable) {
      checks["no_frame_lost"] = {
          {"passed", lost_frames.empty()},
          {"detail", lost_frames.empty() ? "every frame sent reached its agent's pipeline"
                                         : "frames lost or dropped at: " + join(lost_frames)}};
    }

    // The database: profiles learned, records exactly once, maintenance done.
    ojson database = read_database(checks);

    ojson report;
    report["scenario"] = o_.scenario_name;
    report["seats"] = seats_.size();
    report["speed"] = o_.speed;
    report["seed"] = o_.seed;
    report["domain"] = domain_;
    report["startup_s"] = round1(startup_s_);
    report["flight_wall_s"] = round1(wall_s());
    const std::optional<Summary> ack = summarize(ack_all);
    report["lockout_ack_ms"] =
        ack ? ojson{{"p50", ack->p50}, {"p99", ack->p99}, {"max", ack->max}, {"count", ack->count}}
            : ojson(nullptr);
    report["lockout_ack_ms_per_seat"] = summary_json(ack_seat);
    report["lockout_ack_path_ms"] = path_all.json();
    report["lockout_compliance_ms"] = summary_json(compliance_all);
    if (!bench_all.empty() || bench_unacked > 0) {
      report["benchmark"] = {
          {"toggles", bench_all.size() + static_cast<std::size_t>(bench_unacked)},
          {"not_acknowledged", bench_unacked},
          {"all_seats_ack_ms", summary_json(bench_all)},
          {"lockout_on_ack_ms", summary_json(bench_on)},
          {"lockout_off_ack_ms", summary_json(bench_off)},
          {"ack_path_ms",
           {{"per_seat", path_bench.json()}, {"slowest_seat", path_bench_slowest.json()}}},
          {"cpu_per_toggle_ms", toggle_cpu_json()},
          {"what",
           "from the hub's lockout change until every seat's status "
           "acknowledged it (seq held, compressor off), as the hub "
           "measures it (ms resolution)"}};
    }
    const std::optional<Summary> v = summarize(vent);
    report["vent_ms"] = v ? ojson{{"p50", round1(v->p50)},
                                  {"p99", round1(v->p99)},
                                  {"max", round1(v->max)},
                                  {"seats", v->count}}
                          : ojson(nullptr);
    report["vent_path_ms"] = vent_parts.json();
    report["frames"] = {{"sent", sent},
                        {"sent_since_agents_answered", sent_to_agent},
                        {"processed", processed},
                        {"dropped", dropped},
                        {"sequence_gaps", seq_gaps}};
    report["noncompliant_seats"] =
        std::vector<std::string>(noncompliant.begin(), noncompliant.end());
    report["brd_reduction_pct"] =
        reductions.empty()
            ? ojson(nullptr)
            : ojson{{"median", round1(median(reductions))},
                    {"min", round1(*std::min_element(reductions.begin(), reductions.end()))},
                    {"max", round1(*std::max_element(reductions.begin(), reductions.end()))},
                    {"what", "true BRD% (simulator ground truth), comfort before -> after"}};
    report["measured_brd_reduction_pct"] =
        measured_reductions.empty()
            ? ojson(nullptr)
            : ojson{{"median", round1(median(measured_reductions))},
                    {"min", round1(*std::min_element(measured_reductions.begin(),
                                                     measured_reductions.end()))}};
    report["lockouts"] = lockouts;
    if (last_hub_) {
      report["hub_final"] = {{"phase", last_hub_->value("phase", "")},
                             {"cabin", (*last_hub_)["cabin"]},
                             {"lockout", (*last_hub_)["lockout"]}};
    }
    report["resources"] = std::move(resources);
    report["database"] = std::move(database);
    report["events"] = events_;
    report["errors"] = errors_;
    report["per_seat"] = std::move(per_seat);
    report["checks"] = std::move(checks);
    return report;
  }

  // Each seat's "lockout_ack" lines (docs/cabin-sim.md, "Where an acknowledgement's time goes"),
  // by seat and lockout seq; a restarted agent's repeat of a seq already acknowledged is not kept.
  std::map<std::pair<std::string, std::uint32_t>, AckTiming> ack_timings() const {
    std::map<std::pair<std::string, std::uint32_t>, AckTiming> out;
    for (const auto& s : seats_) {
      for (int start = 1; start <= s->agent_starts; ++start) {
        std::istringstream lines(read_file(dir_ + "/seat-" + s->plan.seat_id + ".agent-" +
                                           std::to_string(start) + ".log"));
        for (std::string line; std::getline(lines, line);) {
          if (line.find("\"event\":\"lockout_ack\"") == std::string::npos) continue;
          const json e = json::parse(line, nullptr, false);
          if (!e.is_object()) continue;
          if (auto t = parse_ack_timing(e.value("message", ""))) {
            out.emplace(std::pair{s->plan.seat_id, t->seq}, *t);
          }
        }
      }
    }
    return out;
  }

  // The three parts of every acknowledgement of a lockout change that a seat's log explains;
  // `slowest` gets the parts of the seat the change's all-seats figure waited for.
  struct AckParts {
    std::vector<double> hub_to_seat, in_seat, handoff, seat_to_hub;
    void add(const AckSplit& a) {
      hub_to_seat.push_back(a.hub_to_seat_ms);
      in_seat.push_back(a.in_seat_ms);
      handoff.push_back(a.handoff_ms);
      seat_to_hub.push_back(a.seat_to_hub_ms);
    }
    ojson json() const {
      return {{"hub_to_seat", summary_json(hub_to_seat)},
              {"in_seat", summary_json(in_seat)},
              {"in_seat_handoff", summary_json(handoff)},
              {"seat_to_hub", summary_json(seat_to_hub)}};
    }
  };
  static void add_ack_parts(const LockoutWatch& w,
                            const std::map<std::pair<std::string, std::uint32_t>, AckTiming>& t,
                            AckParts& all, AckParts* bench, AckParts* slowest) {
    const std::string* slowest_id = nullptr;
    double slowest_ms = -1;
    for (const auto& [id, ms] : w.seat_ack_ms) {
      if (ms > slowest_ms) {
        slowest_ms = ms;
        slowest_id = &id;
      }
      const auto it = t.find({id, w.seq});
      if (it == t.end()) continue;
      const AckSplit split = split_ack(ms, it->second);
      all.add(split);
      if (bench) bench->add(split);
    }
    if (slowest == nullptr || slowest_id == nullptr || !w.all_acked_ms) return;
    if (const auto it = t.find({*slowest_id, w.seq}); it != t.end()) {
      slowest->add(split_ack(slowest_ms, it->second));
    }
  }

  // The agent's "safe_state_command" line for its first depressurized frame after the seat's
  // crossing (or just before it, when its own sensor crossed first), from its latest start.
  std::optional<VentTiming> vent_timing(const SeatRun& s, double crossing_wall_ms) const {
    constexpr double kSensorAheadMs = 1000;  // noise: the seat's reading can cross first
    std::istringstream lines(read_file(dir_ + "/seat-" + s.plan.seat_id + ".agent-" +
                                       std::to_string(s.agent_starts) + ".log"));
    for (std::string line; std::getline(lines, line);) {
      if (line.find("\"event\":\"safe_state_command\"") == std::string::npos) continue;
      const json e = json::parse(line, nullptr, false);
      if (!e.is_object()) continue;
      const std::optional<VentTiming> t = parse_vent_timing(e.value("message", ""));
      if (t && t->state == "depressurized" &&
          t->frame_read_wall_ms >= crossing_wall_ms - kSensorAheadMs) {
        return t;
      }
    }
    return std::nullopt;
  }

  struct VentParts {
    std::vector<double> crossing_to_frame, in_agent, command_to_board;
    void add(const VentSplit& v) {
      crossing_to_frame.push_back(v.crossing_to_frame_ms);
      in_agent.push_back(v.in_agent_ms);
      command_to_board.push_back(v.command_to_board_ms);
    }
    ojson json() const {
      return {{"crossing_to_frame", summary_json(crossing_to_frame)},
              {"in_agent", summary_json(in_agent)},
              {"command_to_board", summary_json(command_to_board)}};
    }
  };

  // The supervisor's transitions from the seat's agent logs (every start), with their causes.
  ojson safety_transitions(const SeatRun& s) const {
    ojson out = ojson::array();
    for (int start = 1; start <= s.agent_starts; ++start) {
      std::istringstream lines(
          read_file(dir_ + "/seat-" + s.plan.seat_id + ".agent-" + std::to_string(start) + ".log"));
      for (std::string line; std::getline(lines, line) && out.size() < 40;) {
        if (line.find("\"event\":\"safety\"") == std::string::npos) continue;
        const json e = json::parse(line, nullptr, false);
        if (!e.is_object()) continue;
        out.push_back({{"agent_start", start},
                       {"ts", e.value("ts", "")},
                       {"to", e.value("to", "")},
                       {"cause", e.value("cause", "")}});
      }
    }
    return out;
  }

  ojson read_database(ojson& checks) {
    ojson out = ojson::object();
    auto store = storage::CabinStore::open(db_);
    if (!store) {
      checks["database_readable"] = {{"passed", false}, {"detail", store.error().message}};
      return out;
    }
    auto history = store->history({});
    if (!history) {
      checks["database_readable"] = {{"passed", false}, {"detail", history.error().message}};
      return out;
    }
    std::map<std::string, int> by_kind;
    std::set<std::tuple<std::string, int, std::int64_t>> seen;
    int duplicates = 0;
    ojson findings = ojson::array();
    for (const storage::MaintenanceRecord& r : *history) {
      const std::string kind(storage::to_string(r.kind));
      ++by_kind[kind];
      if (!seen.emplace(r.seat_id, static_cast<int>(r.kind), r.started_ms).second) ++duplicates;
      if (findings.size() < 50) {
        findings.push_back(
            {{"seat", r.seat_id}, {"kind", kind}, {"passed", r.passed}, {"summary", r.summary}});
      }
    }
    out["records"] = by_kind;
    out["findings"] = findings;
    // Every record a seat made reached the hub (the outboxes are empty) and is stored once.
    std::vector<std::string> undelivered;
    for (const auto& s : seats_) {
      const json outbox = json::parse(read_file(s->outbox), nullptr, false);
      if (outbox.is_object() && outbox.contains("records") && !outbox["records"].empty()) {
        undelivered.push_back(s->plan.seat_id + " (" + std::to_string(outbox["records"].size()) +
                              ")");
      }
    }
    checks["records_exactly_once"] = {
        {"passed", duplicates == 0 && undelivered.empty()},
        {"detail", std::to_string(history->size()) + " records stored, " +
                       std::to_string(duplicates) + " duplicated" +
                       (undelivered.empty() ? ", every outbox empty"
                                            : ", still in outboxes: " + join(undelivered))}};
    // Maintenance campaigns: a record of that kind from each seat after it was ordered.
    for (const Maintenance& m : maintenance_) {
      std::vector<std::string> missing;
      int passed = 0;
      for (const std::string& seat : m.seats) {
        const storage::MaintenanceRecord* r = record_of(*history, m, seat);
        if (r == nullptr) {
          missing.push_back(seat);
        } else {
          passed += r->passed ? 1 : 0;
        }
      }
      checks["maintenance_" + m.kind] = {
          {"passed", missing.empty() && !m.seats.empty() && m.seats.size() == seats_.size()},
          {"detail", std::to_string(m.seats.size()) + " seats ordered, " +
                         std::to_string(m.seats.size() - missing.size()) + " records, " +
                         std::to_string(passed) + " passed" +
                         (missing.empty() ? "" : "; no record from " + join(missing))}};
    }
    // Learned settings stored at deboarding.
    if (o_.scenario.contains("deboard") && o_.scenario.contains("flight")) {
      std::vector<std::string> unlearned;
      int learned = 0;
      for (const auto& s : seats_) {
        auto profile = store->profile(s->plan.passenger_id);
        const json l =
            profile ? json::parse(profile->learned_settings_json, nullptr, false) : json();
        if (l.is_object() && l.contains("air_spring_kpa")) {
          ++learned;
        } else {
          unlearned.push_back(s->plan.seat_id);
        }
      }
      out["profiles_learned"] = learned;
      checks["learned_settings_stored"] = {
          {"passed", unlearned.empty()},
          {"detail", std::to_string(learned) + " of " + std::to_string(seats_.size()) +
                         " passengers' profiles hold learned air-spring settings" +
                         (unlearned.empty() ? "" : "; not: " + join(unlearned))}};
    }
    if (!drifting_seats_.empty()) {
      std::vector<std::string> unreported;
      for (const std::string& seat : drifting_seats_) {
        bool found = false;
        for (const storage::MaintenanceRecord& r : *history) {
          found = found || (r.seat_id == seat && r.kind == storage::MaintenanceKind::kFinding);
        }
        if (!found) unreported.push_back(seat);
      }
      checks["drift_reported"] = {
          {"passed", unreported.empty()},
          {"detail", unreported.empty() ? "every drifting cabin sensor is a maintenance finding"
                                        : "no finding for: " + join(unreported)}};
    }
    return out;
  }

  // The record a seat made for an ordered procedure (finished after the order, with 1 s for
  // the clocks), or nullptr. The hub's `maintain` kinds are the stored ones but for the zero check.
  static const storage::MaintenanceRecord* record_of(
      const std::vector<storage::MaintenanceRecord>& history, const Maintenance& m,
      const std::string& seat) {
    for (const storage::MaintenanceRecord& r : history) {
      const std::string kind(storage::to_string(r.kind));
      if (r.seat_id == seat && (kind == m.kind || (m.kind == "zero" && kind == "zero_check")) &&
          static_cast<double>(r.finished_ms) >= m.ordered_wall_ms - 1000.0) {
        return &r;
      }
    }
    return nullptr;
  }

  const RunOptions& o_;
  const std::atomic<bool>& stop_;
  std::ostream& progress_;
  std::vector<SeatPlan> plan_;
  std::vector<std::unique_ptr<SeatRun>> seats_;
  std::unique_ptr<Process> hub_;
  struct ToggleAndQuiet {
    ToggleCpu toggle, quiet;
  };
  std::vector<ToggleAndQuiet> toggle_cpu_;
  int hub_starts_ = 0;
  bool hub_down_ = false;
  std::vector<pid_t> pids_;
  int domain_ = 0;
  std::string dir_, db_, hub_socket_, hub_config_;
  bool made_dir_ = false;
  Clock::time_point started_ = Clock::now();
  Clock::time_point t0_ = Clock::now();
  Clock::time_point last_poll_{};
  Clock::time_point last_progress_{};
  double startup_s_ = 0;
  std::multimap<Clock::time_point, std::function<void()>> timed_;
  std::vector<LockoutWatch> watches_;
  std::string pending_cause_;
  bool pending_bench_ = false;
  std::optional<json> last_hub_;
  std::optional<double> decompression_wall_ms_;
  std::set<std::string> drifting_seats_;
  std::vector<Maintenance> maintenance_;
  ojson events_ = ojson::array();
  std::vector<std::string> errors_;
  std::map<pid_t, Usage> usage_start_;
  Clock::time_point usage_start_at_{};
};

}  // namespace

ojson run_cabin(const RunOptions& options, const std::atomic<bool>& stop, std::ostream& progress) {
  Cabin cabin(options, stop, progress);
  ojson report = cabin.run();
  if (options.progress) progress << "\n" << std::flush;
  return report;
}

}  // namespace cabin_sim
