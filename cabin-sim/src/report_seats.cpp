// The report's per-seat section, from each board's own event log (the truth) and each agent's
// log and last status: compressor runs inside lockouts, venting, frames, comfort, safety.
#include <algorithm>
#include <cstdint>

#include "cabin.hpp"
#include "cabin_sim/board_events.hpp"
#include "cabin_sim/stats.hpp"
#include "common/files.hpp"
#include "report.hpp"

namespace cabin_sim::detail {
namespace {

constexpr double kComplianceMarginMs = 100;  // a run that starts this long after the ack counts
constexpr std::size_t kMaxViolationsShown = 5;

ojson seat_header(const SeatPlan& p) {
  return {{"seat", p.seat_id},
          {"passenger", p.passenger},
          {"passenger_id", p.passenger_id},
          {"recline_deg", p.recline_deg},
          {"posture", p.posture}};
}

// No compressor inside a lockout, from each seat's acknowledgement to the lockout's end.
void compressor_in_lockouts(const std::vector<LockoutWatch>& watches, double ack_bound_ms,
                            const std::string& seat_id, const BoardTimeline& t, ojson& seat,
                            SeatSection& out) {
  int runs = 0;
  double gauge_rise = 0;  // the largest rise of a true air-spring gauge inside a lockout
  ojson violations = ojson::array();
  for (const LockoutWatch& w : watches) {
    if (!w.active || w.initial) continue;
    const auto ack = w.seat_ack_ms.find(seat_id);
    const double from = w.issued_wall_ms +
                        (ack != w.seat_ack_ms.end() ? ack->second : ack_bound_ms) +
                        kComplianceMarginMs;
    const double to = w.ended_wall_ms ? *w.ended_wall_ms : wall_ms();
    if (to <= from) continue;
    gauge_rise = std::max(gauge_rise, t.max_gauge_rise_kpa(from, to));
    for (double run : t.compressor_runs(from, to)) {
      ++runs;
      if (violations.size() < kMaxViolationsShown) {
        violations.push_back({{"lockout_seq", w.seq},
                              {"ms_after_lockout", round1(run - w.issued_wall_ms)},
                              {"ms_before_lockout_end", round1(to - run)}});
      }
    }
  }
  seat["compressor_runs_in_lockout"] = runs;
  seat["gauge_rise_in_lockout_kpa"] = round2(gauge_rise);
  out.max_gauge_rise = std::max(out.max_gauge_rise, gauge_rise);
  if (runs > 0) seat["compressor_runs"] = violations;
  if (runs > 0) out.compressor_violations.push_back(seat_id);
}

// Venting after the true cabin pressure crossed 55.2 kPa, and for a vent that came after the
// crossing, where its time went (docs/cabin-sim.md); the agent's timing is in its latest log.
void venting(const SeatRun& s, const std::string& dir, const BoardTimeline& t, ojson& seat,
             SeatSection& out) {
  if (t.crossings.empty()) return;
  const double crossing = t.crossings.front();
  const std::optional<double> v = t.vent_latency_ms(crossing);
  seat["vent_ms"] = v ? ojson(round1(*v)) : ojson(nullptr);
  if (!v) {
    out.not_vented.push_back(s.plan.seat_id);
    return;
  }
  out.vent.push_back(*v);
  if (*v <= 0) return;
  const std::string log = agent_log_path(dir, s.plan.seat_id, s.agent_starts);
  const std::optional<VentTiming> a =
      vent_timing_after(common::read_file(log).value_or(""), crossing);
  if (!a) return;
  const VentSplit split = split_vent(crossing, crossing + *v, *a);
  out.vent_parts.add(split);
  seat["vent_path_ms"] = {{"crossing_to_frame", round2(split.crossing_to_frame_ms)},
                          {"in_agent", round2(split.in_agent_ms)},
                          {"command_to_board", round2(split.command_to_board_ms)}};
}

// Frames: what the board sent since the agent first answered, against what it processed.
void seat_frames(const SeatRun& s, const BoardTimeline& t, ojson& seat, SeatSection& out) {
  const std::uint64_t board_sent = t.final_frames_sent.value_or(0);
  const std::uint64_t board_to_agent = t.final_frames_sent_commanded.value_or(0);
  out.sent += board_sent;
  out.sent_to_agent += board_to_agent;
  ojson frames = {{"sent", board_sent}, {"sent_since_agent_answered", board_to_agent}};
  if (s.final_status) {
    const json& f = *s.final_status;
    const std::uint64_t done = f["frames"].value("processed", std::uint64_t{0});
    const std::uint64_t drop = f["decoder"].value("dropped_total", std::uint64_t{0});
    const std::uint64_t gaps = f["decoder"].value("lost_frames", std::uint64_t{0});
    frames["processed"] = done;
    frames["dropped"] = drop;
    frames["sequence_gaps"] = gaps;
    out.processed += done;
    out.dropped += drop;
    out.seq_gaps += gaps;
    const bool comparable = !s.agent_killed && !s.was_unplugged;
    frames["comparable"] = comparable;
    if (comparable) {
      // One frame at the start is ambiguous: the board counts from the first command it
      // applied, and the frame written while that command was on its way may or may not
      // be one the agent read. Anything beyond that one is lost.
      const std::int64_t missing =
          static_cast<std::int64_t>(board_to_agent) - 1 - static_cast<std::int64_t>(done);
      frames["lost"] = std::max<std::int64_t>(0, missing) + static_cast<std::int64_t>(gaps);
      if (missing > 0 || gaps > 0 || drop > 0) out.lost_frames.push_back(s.plan.seat_id);
    } else {
      out.frames_comparable = false;
    }
  }
  seat["frames"] = frames;
}

// The reduction of `key` from before to after, % of before; nullopt without both.
std::optional<double> reduction(const ojson& b, const ojson& a, const char* key) {
  if (!b.is_object() || !a.is_object() || !b.contains(key) || !a.contains(key)) {
    return std::nullopt;
  }
  const double before = b[key].get<double>();
  const double after = a[key].get<double>();
  if (before <= 0) return std::nullopt;
  return 100.0 * (before - after) / before;
}

void seat_comfort(const SeatRun& s, ojson& seat, SeatSection& out) {
  seat["before"] = s.comfort_before;
  seat["after"] = s.comfort_after;
  if (auto r = reduction(s.comfort_before, s.comfort_after, "true_brd_pct")) {
    seat["brd_reduction_pct"] = round1(*r);
    out.reductions.push_back(*r);
  }
  if (auto r = reduction(s.comfort_before, s.comfort_after, "brd_pct")) {
    seat["measured_brd_reduction_pct"] = round1(*r);
    out.measured_reductions.push_back(*r);
  }
  if (s.comfort_after.is_object() && s.reported_passenger != s.plan.passenger_id) {
    out.wrong_passenger.push_back(s.plan.seat_id + " reports '" + s.reported_passenger + "'");
  }
}

// The supervisor's transitions from the seat's agent logs (every start), with their causes.
ojson safety_transitions(const SeatRun& s, const std::string& dir) {
  ojson out = ojson::array();
  for (int start = 1; start <= s.agent_starts; ++start) {
    const std::string log = agent_log_path(dir, s.plan.seat_id, start);
    add_safety_transitions(common::read_file(log).value_or(""), start, out);
  }
  return out;
}

double min_of(const std::vector<double>& v) { return *std::min_element(v.begin(), v.end()); }
double max_of(const std::vector<double>& v) { return *std::max_element(v.begin(), v.end()); }

}  // namespace

SeatSection Cabin::seat_section() const {
  SeatSection out;
  for (const auto& s : seats_) {
    const BoardTimeline t = BoardTimeline::parse(common::read_file(s->events).value_or(""));
    ojson seat = seat_header(s->plan);
    compressor_in_lockouts(watches_, o_.ack_bound_ms, s->plan.seat_id, t, seat, out);
    venting(*s, dir_, t, seat, out);
    seat_frames(*s, t, seat, out);
    seat_comfort(*s, seat, out);
    seat["agent_starts"] = s->agent_starts;
    seat["safety"] = safety_transitions(*s, dir_);
    out.per_seat.push_back(std::move(seat));
  }
  return out;
}

void Cabin::seat_checks(const SeatSection& seats, ojson& checks) const {
  checks["no_compressor_in_lockout"] = {
      {"passed", seats.compressor_violations.empty()},
      {"detail", seats.compressor_violations.empty()
                     ? "no compressor run after a seat acknowledged a lockout, until its end"
                     : "compressor ran in a lockout: " + join(seats.compressor_violations)},
      // The compressor is the only source of air, so no run means no inflation; the true
      // gauge can still rise a little as the cabin climbs around closed air-springs.
      {"max_gauge_rise_kpa", round2(seats.max_gauge_rise)}};
  if (decompression_wall_ms_) {
    checks["vented_after_decompression"] = {
        {"passed", seats.not_vented.empty() && seats.vent.size() == seats_.size()},
        {"detail", seats.not_vented.empty() ? std::to_string(seats.vent.size()) + " seats vented"
                                            : "not vented: " + join(seats.not_vented)}};
  }
  if (o_.scenario.contains("comfort")) {
    checks["profiles_applied"] = {
        {"passed", seats.wrong_passenger.empty()},
        {"detail", seats.wrong_passenger.empty() ? "every seat reports its assigned passenger"
                                                 : join(seats.wrong_passenger)}};
  }
  if (seats.frames_comparable) {
    checks["no_frame_lost"] = {
        {"passed", seats.lost_frames.empty()},
        {"detail", seats.lost_frames.empty()
                       ? "every frame sent reached its agent's pipeline"
                       : "frames lost or dropped at: " + join(seats.lost_frames)}};
  }
}

void vent_and_frame_fields(const SeatSection& seats, ojson& report) {
  const std::optional<Summary> v = summarize(seats.vent);
  report["vent_ms"] = v ? ojson{{"p50", round1(v->p50)},
                                {"p99", round1(v->p99)},
                                {"max", round1(v->max)},
                                {"seats", v->count}}
                        : ojson(nullptr);
  report["vent_path_ms"] = seats.vent_parts.json();
  report["frames"] = {{"sent", seats.sent},
                      {"sent_since_agents_answered", seats.sent_to_agent},
                      {"processed", seats.processed},
                      {"dropped", seats.dropped},
                      {"sequence_gaps", seats.seq_gaps}};
}

void comfort_fields(const SeatSection& seats, ojson& report) {
  const std::vector<double>& r = seats.reductions;
  report["brd_reduction_pct"] =
      r.empty() ? ojson(nullptr)
                : ojson{{"median", round1(median(r))},
                        {"min", round1(min_of(r))},
                        {"max", round1(max_of(r))},
                        {"what", "true BRD% (simulator ground truth), comfort before -> after"}};
  const std::vector<double>& m = seats.measured_reductions;
  report["measured_brd_reduction_pct"] =
      m.empty() ? ojson(nullptr) : ojson{{"median", round1(median(m))}, {"min", round1(min_of(m))}};
}

}  // namespace cabin_sim::detail
