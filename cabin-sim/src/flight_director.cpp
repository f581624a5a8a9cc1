// The flight director: walks the scenario's actions at their (scaled) times, and between them
// runs the timed seat moves and follows the hub.
#include <signal.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <stdexcept>
#include <thread>

#include "cabin.hpp"
#include "cabin_sim/board_events.hpp"
#include "common/files.hpp"

namespace cabin_sim::detail {
namespace {

constexpr double kIdlePollMs = 20;
// Seat moves still scheduled at the end (a deboarding near it) get this long to run.
constexpr auto kDrain = std::chrono::seconds(5);

}  // namespace

double Cabin::flight_s() const {
  return std::chrono::duration<double>(Clock::now() - t0_).count() * o_.speed;
}

double Cabin::wall_s() const { return std::chrono::duration<double>(Clock::now() - t0_).count(); }

void Cabin::event(const std::string& what) {
  events_.push_back({{"t_s", round1(flight_s())}, {"wall_s", round2(wall_s())}, {"what", what}});
  if (o_.progress) progress_ << "\n  " << what << std::flush;
}

void Cabin::line(const std::string& text) {
  if (!o_.progress) return;
  const auto now = Clock::now();
  if (std::chrono::duration<double, std::milli>(now - last_progress_).count() < kProgressEveryMs) {
    return;
  }
  last_progress_ = now;
  progress_ << "\n" << text << std::flush;
}

void Cabin::fly() {
  t0_ = Clock::now();
  event("flight starts: " + std::to_string(seats_.size()) + " seats, speed " +
        std::to_string(o_.speed).substr(0, 5) + "x, scenario " + o_.scenario_name);
  for (const FlightAction& a : o_.scenario.actions) {
    wait_until(t0_ + s_duration(a.t_s / o_.speed));
    if (stop_) break;
    if (a.name == "end") break;
    try {
      execute(a);
    } catch (const std::exception& error) {
      event(o_.scenario.origin + ":" + std::to_string(a.line) + ": " + error.what());
      errors_.push_back(o_.scenario.origin + ":" + std::to_string(a.line) + ": " + error.what());
    }
  }
  // Seat moves still scheduled and the last lockout's compliance.
  const auto drain = Clock::now() + kDrain;
  wait_until(timed_.empty() ? Clock::now() : std::min(drain, timed_.rbegin()->first));
  if (stop_) event("stopped by a signal: stopping the cabin");
}

void Cabin::wait_until(Clock::time_point deadline) {
  while (!stop_) {
    run_timed();
    poll();
    watch_children();
    follow_cuts();
    const auto now = Clock::now();
    if (now >= deadline) return;
    // Faster while a lockout change awaits acknowledgement: its compliance is timed by polling.
    const double poll_ms = watch_pending() ? kWatchPollMs : kIdlePollMs;
    std::this_thread::sleep_for(std::min<Clock::duration>(deadline - now, ms_duration(poll_ms)));
  }
}

void Cabin::run_timed() {
  while (!timed_.empty() && timed_.begin()->first <= Clock::now() && !stop_) {
    auto f = std::move(timed_.begin()->second);
    timed_.erase(timed_.begin());
    f();
  }
}

void Cabin::at(Clock::time_point when, std::function<void()> f) {
  timed_.emplace(when, std::move(f));
}

std::vector<SeatRun*> Cabin::seats_of(const FlightAction& a) const {
  std::vector<SeatRun*> out;
  for (int i : select_seats(plan_, a.text("seat", "all"))) {
    out.push_back(seats_[static_cast<std::size_t>(i)].get());
  }
  return out;
}

// ---- the scenario's actions ---------------------------------------------------------------------

void Cabin::execute(const FlightAction& a) {
  using Action = void (Cabin::*)(const FlightAction&);
  static const std::map<std::string, Action> actions = {
      {"board", &Cabin::board_or_deboard},
      {"deboard", &Cabin::board_or_deboard},
      {"phase", &Cabin::phase},
      {"lockout", &Cabin::lockout},
      {"flight", &Cabin::flight},
      {"decompression", &Cabin::decompression},
      {"cabin_sensor_drift", &Cabin::cabin_sensor_drift},
      {"supply_volts", &Cabin::supply_volts},
      {"unplug", &Cabin::unplug_or_replug},
      {"replug", &Cabin::unplug_or_replug},
      {"kill_agent", &Cabin::kill_agent},
      {"start_agent", &Cabin::restart_agent},
      {"kill_hub", &Cabin::kill_hub},
      {"start_hub", &Cabin::restart_hub},
      {"reset", &Cabin::reset},
      {"reset_depressurization", &Cabin::reset_depressurization},
      {"maintain", &Cabin::maintain},
      {"comfort", &Cabin::comfort},
      {"toggle_lockouts", &Cabin::toggle_lockouts},
      {"net_loss", &Cabin::net_loss},
      {"net_cut", &Cabin::net_cut},
      {"lose_node", &Cabin::lose_node},
  };
  const auto it = actions.find(a.name);
  if (it == actions.end()) {
    throw std::runtime_error("action '" + a.name + "' is not implemented (line " +
                             std::to_string(a.line) + ")");
  }
  (this->*(it->second))(a);
}

// Passengers sit down (or leave) one after the other over over_s.
void Cabin::board_or_deboard(const FlightAction& a) {
  const double over_wall_s = a.number("over_s", 0) / o_.speed;
  const auto now = Clock::now();
  for (std::size_t i = 0; i < seats_.size(); ++i) {
    SeatRun* s = seats_[i].get();
    const auto when =
        now + s_duration(over_wall_s * static_cast<double>(i) / static_cast<double>(seats_.size()));
    if (a.name == "board") {
      at(when, [this, s] { sit_down(*s); });
    } else {
      at(when, [this, s] {
        board_event(*s, "leave");
        s->seated = false;
      });
    }
  }
  event(a.name + " over " + std::to_string(static_cast<int>(a.number("over_s", 0))) + " flight s");
}

void Cabin::phase(const FlightAction& a) {
  pending_cause_ = "phase " + a.arg;
  if (auto r = hub_command({{"cmd", "phase"}, {"phase", a.arg}}, "phase " + a.arg)) {
    event("phase " + r->value("from", std::string("?")) + " -> " + a.arg);
  }
}

void Cabin::lockout(const FlightAction& a) {
  json request = {{"cmd", "lockout"}, {"on", a.arg == "on"}};
  if (a.arg == "on") request["reason"] = a.text("reason", "crew");
  pending_cause_ = "lockout " + a.arg + (a.arg == "on" ? " " + a.text("reason", "crew") : "");
  if (hub_command(request, pending_cause_)) event(pending_cause_);
}

// The cabin pressure from here, at every board: rates and the cruise scaled by the speed.
void Cabin::flight(const FlightAction& a) {
  char text[200];
  std::snprintf(text, sizeof text,
                "flight ground_s=0 cruise_kpa=%.3f climb_fpm=%.1f cruise_s=%.3f "
                "descent_fpm=%.1f",
                a.number("cruise_kpa", 77.9), a.number("climb_fpm", 500) * o_.speed,
                a.number("cruise_s", 1800) / o_.speed, a.number("descent_fpm", 300) * o_.speed);
  for (auto& s : seats_) board_event(*s, text);
  event("cabin pressure: climb to " + std::to_string(a.number("cruise_kpa", 77.9)).substr(0, 4) +
        " kPa, cruise, descent");
}

void Cabin::decompression(const FlightAction& a) {
  char text[120];
  std::snprintf(text, sizeof text, "rapid_decompression final_kpa=%.2f tau_s=%.2f",
                a.number("final_kpa", 18.8), a.number("tau_s", 3));
  decompression_wall_ms_ = wall_ms();
  for (auto& s : seats_) board_event(*s, text);
  event("rapid decompression");
}

void Cabin::cabin_sensor_drift(const FlightAction& a) {
  char text[80];
  std::snprintf(text, sizeof text, "cabin_sensor_drift kpa_per_min=%.3f",
                a.number("kpa_per_min", 0.5) * o_.speed);
  for (SeatRun* s : seats_of(a)) {
    board_event(*s, text);
    drifting_seats_.insert(s->plan.seat_id);
    event("seat " + s->plan.seat_id + ": cabin-pressure sensor starts drifting");
  }
}

void Cabin::supply_volts(const FlightAction& a) {
  char text[64];
  std::snprintf(text, sizeof text, "supply_volts volts=%.2f", a.number("volts", 19));
  for (SeatRun* s : seats_of(a)) {
    board_event(*s, text);
    event("seat " + s->plan.seat_id + ": supply " + text);
  }
}

void Cabin::unplug_or_replug(const FlightAction& a) {
  const bool unplug = a.name == "unplug";
  for (SeatRun* s : seats_of(a)) {
    s->board->signal(unplug ? SIGUSR1 : SIGUSR2);
    s->unplugged = unplug;
    s->was_unplugged = s->was_unplugged || s->unplugged;
    event("seat " + s->plan.seat_id + ": board " + (unplug ? "unplugged" : "plugged back in"));
  }
}

void Cabin::kill_agent(const FlightAction& a) {
  for (SeatRun* s : seats_of(a)) {
    s->agent->signal(SIGKILL);
    s->agent->stop(milliseconds(2000));
    s->agent_killed = true;
    event("seat " + s->plan.seat_id + ": seat-agent killed (SIGKILL)");
  }
}

void Cabin::restart_agent(const FlightAction& a) {
  for (SeatRun* s : seats_of(a)) {
    if (s->agent->running()) continue;
    start_agent(*s);
    event("seat " + s->plan.seat_id + ": seat-agent restarted");
  }
}

void Cabin::kill_hub(const FlightAction&) {
  hub_->signal(SIGKILL);
  hub_->stop(milliseconds(2000));
  hub_down_ = true;
  event("cabin-hub killed (SIGKILL)");
}

void Cabin::restart_hub(const FlightAction&) {
  pending_cause_ = kHubRestartCause;
  start_hub();
  hub_down_ = false;
  event("cabin-hub restarted on the same database");
}

void Cabin::reset(const FlightAction& a) {
  for (SeatRun* s : seats_of(a)) {
    const std::string& id = s->plan.seat_id;
    if (hub_command({{"cmd", "reset"}, {"seat", id}}, "reset " + id)) {
      event("seat " + id + ": reset of latched faults sent");
    }
  }
}

void Cabin::reset_depressurization(const FlightAction&) {
  if (hub_command({{"cmd", "reset_depressurization"}}, "reset depressurization")) {
    event("depressurization alarm reset");
  }
}

void Cabin::maintain(const FlightAction& a) {
  Maintenance m{a.arg, wall_ms(), {}};
  for (SeatRun* s : seats_of(a)) {
    const std::string& id = s->plan.seat_id;
    if (hub_command({{"cmd", "maintain"}, {"seat", id}, {"kind", a.arg}},
                    "maintain " + id + " " + a.arg)) {
      m.seats.push_back(id);
    }
  }
  event("maintenance '" + a.arg + "' started on " + std::to_string(m.seats.size()) + " seats");
  maintenance_.push_back(std::move(m));
  if (a.has("timeout_s")) wait_for_records(maintenance_.back(), a.number("timeout_s", 60));
}

void Cabin::comfort(const FlightAction& a) { comfort_mark(a.arg == "before"); }

void Cabin::toggle_lockouts(const FlightAction& a) {
  run_toggles(static_cast<int>(a.number("count", 100)), a.number("gap_ms", 100));
}

// ---- what the actions wait for and measure ------------------------------------------------------

// Holds the flight until every seat ordered has a record of the procedure in the hub's
// database, or the timeout (wall seconds).
void Cabin::wait_for_records(const Maintenance& m, double timeout_s) {
  const auto deadline = Clock::now() + s_duration(timeout_s);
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

void Cabin::sit_down(SeatRun& s) {
  char text[160];
  std::snprintf(text, sizeof text, "sit_down passenger=%s posture=%s recline_deg=%.0f",
                s.plan.passenger.c_str(), s.plan.posture.c_str(), s.plan.recline_deg);
  board_event(s, text);
  s.seated = true;
  s.sat_down_wall_ms = wall_ms();
  hub_command({{"cmd", "assign"}, {"seat", s.plan.seat_id}, {"passenger", s.plan.passenger_id}},
              "assign " + s.plan.seat_id);
}

// Every seat's comfort as its agent measures it and as the board's truth has it, and the
// passenger the hub says the seat has.
void Cabin::comfort_mark(bool before) {
  const std::optional<json> hub = hub_status();
  std::map<std::string, std::string> reported;
  if (hub) {
    for (const json& seat : (*hub)["seats"]) {
      reported[seat.value("seat", "")] = seat.value("passenger", "");
    }
  }
  int measured = 0;
  for (auto& s : seats_) {
    measured += measure_comfort(*s, before) ? 1 : 0;
    s->reported_passenger = reported[s->plan.seat_id];
  }
  event(std::string("comfort ") + (before ? "before" : "after") + ": " + std::to_string(measured) +
        " seats measured");
}

// False when the agent did not answer (the board's truth is still taken).
bool Cabin::measure_comfort(SeatRun& s, bool before) {
  ojson c = {{"flight_s", round1(flight_s())}};
  const std::optional<json> st = agent_status(s);
  if (st) {
    c["brd_pct"] = (*st)["metrics"].value("brd_percent", 0.0);
    c["peak_kpa"] = (*st)["metrics"].value("peak_kpa", 0.0);
    c["contact_area_m2"] = (*st)["metrics"].value("contact_area_m2", 0.0);
    c["air_spring_kpa"] = (*st)["pneumatics"]["gauge_kpa"];
    c["mode"] = (*st)["control"].value("mode", "");
    c["safety"] = (*st)["safety"].value("state", "");
  }
  const BoardTimeline t = BoardTimeline::parse(common::read_file(s.events).value_or(""));
  if (auto truth = t.truth_at(wall_ms())) c["true_brd_pct"] = round2(truth->brd_pct);
  (before ? s.comfort_before : s.comfort_after) = c;
  return st.has_value();
}

}  // namespace cabin_sim::detail
