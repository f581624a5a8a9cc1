// The report at the end of the flight: the processes stopped, each section gathered, its checks,
// and whether the work directory stays.
#include "report.hpp"

#include <cmath>
#include <filesystem>

#include "cabin.hpp"
#include "cabin_sim/stats.hpp"
#include "common/files.hpp"

namespace cabin_sim::detail {
namespace {

void add_bench(const LockoutWatch& w, LockoutSection& l) {
  if (!w.all_acked_ms) {
    ++l.bench_unacked;
    return;
  }
  l.bench_all.push_back(*w.all_acked_ms);
  (w.active ? l.bench_on : l.bench_off).push_back(*w.all_acked_ms);
}

// A scenario's lockout on is judged when it lasted the bound, or when every seat got there
// before it ended; a seat whose agent was killed is not held to it.
void judge_compliance(const LockoutWatch& w, const RunOptions& o, const Seats& seats,
                      LockoutSection& l) {
  ++l.scenario_lockouts;
  if (w.all_compliant_ms) l.compliance_all.push_back(*w.all_compliant_ms);
  const double bound_ms = o.compliance_bound_s * 1000.0;
  const double lasted_ms = (w.ended_wall_ms ? *w.ended_wall_ms : wall_ms()) - w.issued_wall_ms;
  if (lasted_ms < bound_ms && !w.all_compliant_ms) return;
  ++l.judged_lockouts;
  for (const auto& s : seats) {
    const auto it = w.seat_compliant_ms.find(s->plan.seat_id);
    if (it == w.seat_compliant_ms.end() || it->second > bound_ms) {
      if (!s->agent_killed && w.expected_seats.contains(s->plan.seat_id)) {
        l.noncompliant.insert(s->plan.seat_id);
      }
    }
  }
}

ojson lockout_entry(const LockoutWatch& w) {
  return {{"seq", w.seq},
          {"active", w.active},
          {"reason", w.reason},
          {"cause", w.cause},
          {"seats", w.expected_seats.size()},
          {"all_acked_ms", w.all_acked_ms ? ojson(*w.all_acked_ms) : ojson(nullptr)},
          {"all_compliant_ms",
           w.all_compliant_ms ? ojson(std::round(*w.all_compliant_ms)) : ojson(nullptr)}};
}

void lockout_checks(const LockoutSection& l, const RunOptions& o, ojson& checks) {
  checks["lockouts_acknowledged"] = {
      {"passed", l.unacked == 0},
      {"detail", std::to_string(l.unacked) +
                     " lockout changes not acknowledged by every seat within " +
                     std::to_string(static_cast<int>(o.ack_bound_ms)) + " ms (" +
                     std::to_string(static_cast<int>(kRejoinBoundMs)) +
                     " ms for a restarted hub's restored state; a change replaced sooner is "
                     "judged by the one that replaced it)"}};
  checks["lockouts_compliant"] = {
      {"passed", l.noncompliant.empty()},
      {"detail",
       l.noncompliant.empty()
           ? "every seat compliant within " +
                 std::to_string(static_cast<int>(o.compliance_bound_s)) + " s in " +
                 std::to_string(l.judged_lockouts) + " of " + std::to_string(l.scenario_lockouts) +
                 " lockouts (the others ended sooner)"
           : "not compliant in time: " +
                 join(std::vector<std::string>(l.noncompliant.begin(), l.noncompliant.end()))},
      {"judged_lockouts", l.judged_lockouts}};
}

void lockout_fields(const LockoutSection& l, ojson& report) {
  const std::optional<Summary> ack = summarize(l.ack_all);
  report["lockout_ack_ms"] =
      ack ? ojson{{"p50", ack->p50}, {"p99", ack->p99}, {"max", ack->max}, {"count", ack->count}}
          : ojson(nullptr);
  report["lockout_ack_ms_per_seat"] = summary_json(l.ack_seat);
  report["lockout_ack_path_ms"] = l.path_all.json();
  report["lockout_compliance_ms"] = summary_json(l.compliance_all);
  if (!l.rejoin_all.empty()) report["hub_rejoin_ack_ms"] = summary_json(l.rejoin_all);
}

ojson benchmark_json(const LockoutSection& l, const std::vector<ToggleAndQuiet>& toggle_cpu) {
  return {{"toggles", l.bench_all.size() + static_cast<std::size_t>(l.bench_unacked)},
          {"not_acknowledged", l.bench_unacked},
          {"all_seats_ack_ms", summary_json(l.bench_all)},
          {"lockout_on_ack_ms", summary_json(l.bench_on)},
          {"lockout_off_ack_ms", summary_json(l.bench_off)},
          {"ack_path_ms",
           {{"per_seat", l.path_bench.json()}, {"slowest_seat", l.path_bench_slowest.json()}}},
          {"cpu_per_toggle_ms", toggle_cpu_json(toggle_cpu)},
          {"what",
           "from the hub's lockout change until every seat's status "
           "acknowledged it (seq held, compressor off), as the hub "
           "measures it (ms resolution)"}};
}

bool all_passed(const ojson& checks) {
  bool all = true;
  for (const auto& [name, check] : checks.items()) all = all && check.value("passed", false);
  return all;
}

}  // namespace

ojson Cabin::finish() {
  // Resources in steady state, over the flight.
  ojson resources = measure_resources();
  stop_for_report();
  ojson left = no_process_left();
  ojson report = build_report(std::move(resources));
  report["checks"]["no_process_left"] = std::move(left);
  const bool all = all_passed(report["checks"]);
  report["passed"] = all && errors_.empty();
  settle_work_dir(report, all);
  return report;
}

// Removed when this run made it and every check passed, unless asked to keep it or a process
// died (its logs are what explains it).
void Cabin::settle_work_dir(ojson& report, bool all_checks_passed) {
  report["work_dir"] = dir_;
  if (made_dir_ && !o_.keep_work_dir && !keep_dir_ && all_checks_passed) {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
    report["work_dir"] = nullptr;
  }
}

ojson Cabin::build_report(ojson resources) {
  ojson checks = ojson::object();
  LockoutSection lockouts = lockout_section();
  lockout_checks(lockouts, o_, checks);
  SeatSection seats = seat_section();
  seat_checks(seats, checks);
  ojson database = read_database(checks);  // the database's own checks follow the seats'

  ojson report = run_fields();
  lockout_fields(lockouts, report);
  if (!lockouts.bench_all.empty() || lockouts.bench_unacked > 0) {
    report["benchmark"] = benchmark_json(lockouts, toggle_cpu_);
  }
  vent_and_frame_fields(seats, report);
  report["noncompliant_seats"] =
      std::vector<std::string>(lockouts.noncompliant.begin(), lockouts.noncompliant.end());
  comfort_fields(seats, report);
  report["lockouts"] = std::move(lockouts.lockouts);
  if (last_hub_) {
    report["hub_final"] = {{"phase", last_hub_->value("phase", "")},
                           {"cabin", (*last_hub_)["cabin"]},
                           {"lockout", (*last_hub_)["lockout"]}};
  }
  report["resources"] = std::move(resources);
  report["database"] = std::move(database);
  report["events"] = events_;
  report["errors"] = errors_;
  report["per_seat"] = std::move(seats.per_seat);
  network_checks(report, checks);
  report["checks"] = std::move(checks);
  return report;
}

ojson Cabin::run_fields() const {
  ojson report;
  report["scenario"] = o_.scenario_name;
  report["seats"] = seats_.size();
  report["speed"] = o_.speed;
  report["seed"] = o_.seed;
  report["domain"] = domain_;
  // The flight's throwaway PKI: DDS Security's builtin plugins on every node.
  report["security"] = o_.insecure ? "insecure" : "dds-security";
  report["hosts"] = o_.hosts == RunOptions::Hosts::kNetns ? "netns" : "processes";
  report["discovery"] = o_.discovery;
  report["startup_s"] = round1(startup_s_);
  report["flight_wall_s"] = round1(wall_s());
  return report;
}

// Each seat's acknowledgement timings from every start of its agent; a restarted agent's repeat
// of a seq already acknowledged is not kept.
AckTimings Cabin::ack_timings() const {
  AckTimings out;
  for (const auto& s : seats_) {
    for (int start = 1; start <= s->agent_starts; ++start) {
      const std::string log = agent_log_path(dir_, s->plan.seat_id, start);
      add_ack_timings(common::read_file(log).value_or(""), s->plan.seat_id, out);
    }
  }
  return out;
}

LockoutSection Cabin::lockout_section() const {
  LockoutSection l;
  const AckTimings timings = ack_timings();
  for (const LockoutWatch& w : watches_) {
    if (w.initial) continue;
    add_ack_parts(w, timings, l.path_all, w.bench ? &l.path_bench : nullptr,
                  w.bench ? &l.path_bench_slowest : nullptr);
    if (w.bench) add_bench(w, l);
    if (w.all_acked_ms) (w.rejoin ? l.rejoin_all : l.ack_all).push_back(*w.all_acked_ms);
    if (!w.rejoin) {
      for (const auto& [id, ms] : w.seat_ack_ms) l.ack_seat.push_back(ms);
    }
    const double bound_ms = w.rejoin ? kRejoinBoundMs : o_.ack_bound_ms;
    const bool acked_in_bound = w.all_acked_ms && *w.all_acked_ms <= bound_ms;
    // A change the hub replaced before the bound is judged by its successor: a seat applies
    // (and acknowledges) the latest lockout, and the hub's status shows only that one.
    const bool replaced_sooner =
        w.ended_wall_ms && *w.ended_wall_ms - w.issued_wall_ms < bound_ms && !w.all_acked_ms;
    if (!acked_in_bound && !replaced_sooner && !w.expected_seats.empty()) ++l.unacked;
    if (w.active && !w.bench) judge_compliance(w, o_, seats_, l);
    if (!w.bench) l.lockouts.push_back(lockout_entry(w));
  }
  return l;
}

}  // namespace cabin_sim::detail
