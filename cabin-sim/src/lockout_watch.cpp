// Following the hub: its status polled, each lockout change tracked until every seat has
// acknowledged it (and, for a lockout on, complied), and the progress line.
#include <algorithm>
#include <chrono>
#include <cstdio>

#include "cabin.hpp"

namespace cabin_sim::detail {

bool Cabin::watch_pending() const {
  return !watches_.empty() && !watches_.back().all_acked_ms && !watches_.back().ended_wall_ms;
}

std::set<std::string> Cabin::connected_seats() const {
  std::set<std::string> out;
  for (const auto& s : seats_) {
    if (s->agent && s->agent->running() && !s->cut_off) out.insert(s->plan.seat_id);
  }
  return out;
}

void Cabin::poll(bool force) {
  const auto now = Clock::now();
  const double since_ms = std::chrono::duration<double, std::milli>(now - last_poll_).count();
  if (!force && since_ms < (watch_pending() ? kWatchPollMs : kHubPollMs)) return;
  last_poll_ = now;
  const std::optional<json> st = hub_status();
  if (st) {
    last_hub_ = *st;
    track_lockout(*st);
  }
  if (o_.progress &&
      std::chrono::duration<double, std::milli>(now - last_progress_).count() >= kProgressEveryMs) {
    last_progress_ = now;
    show_progress(st);
  }
}

void Cabin::track_lockout(const json& st) {
  const json& l = st["lockout"];
  const std::uint32_t seq = l.value("seq", 0U);
  const double wall = wall_ms();
  if (watches_.empty() || seq != watches_.back().seq) {
    if (!watches_.empty() && watches_.back().seq > seq) {
      // A restarted hub continues from the largest seq the seats acknowledged; an older seq
      // would mean it went back. Recorded, not tracked.
      event("the hub's lockout seq went back from " + std::to_string(watches_.back().seq) + " to " +
            std::to_string(seq));
    }
    begin_watch(l, wall);
  }
  LockoutWatch& w = watches_.back();
  if (w.ended_wall_ms) return;
  follow_watch(w, st, wall);
}

void Cabin::begin_watch(const json& lockout, double wall) {
  LockoutWatch w;
  w.initial = watches_.empty();
  w.seq = lockout.value("seq", 0U);
  w.active = lockout.value("active", false);
  w.reason = lockout.value("reason", "");
  w.cause = pending_cause_.empty() ? "hub (" + w.reason + ")" : pending_cause_;
  w.rejoin = pending_cause_ == kHubRestartCause;
  w.bench = pending_bench_;
  pending_cause_.clear();
  w.issued_wall_ms = lockout.value("since_ms", wall);
  // The previous change ended when the hub made this one (not when we noticed it).
  if (!watches_.empty() && !watches_.back().ended_wall_ms) {
    watches_.back().ended_wall_ms = w.issued_wall_ms;
  }
  w.expected_seats = connected_seats();
  watches_.push_back(std::move(w));
}

void Cabin::follow_watch(LockoutWatch& w, const json& st, double wall) {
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
  const auto every_expected = [&](const std::map<std::string, double>& done) {
    return !w.expected_seats.empty() &&
           std::all_of(w.expected_seats.begin(), w.expected_seats.end(),
                       [&](const std::string& id) { return done.contains(id); });
  };
  if (!w.all_acked_ms && every_expected(w.seat_ack_ms)) {
    double slowest = 0;
    for (const std::string& id : w.expected_seats) slowest = std::max(slowest, w.seat_ack_ms[id]);
    w.all_acked_ms = slowest;
  }
  if (w.active && !w.all_compliant_ms && every_expected(w.seat_compliant_ms)) {
    w.all_compliant_ms = wall - w.issued_wall_ms;
  }
}

void Cabin::show_progress(const std::optional<json>& st) {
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

}  // namespace cabin_sim::detail
