// The status document (the control protocol's "status", cabin-ctl status): phase, lockout and
// its compliance, the cabin's pressure, one entry per seat in cabin order, the counters.
#include <algorithm>
#include <map>
#include <set>

#include "hub_service/hub_service.hpp"
#include "internal/names.hpp"

namespace cabin_hub {
namespace {

using detail::command_name;
using detail::fault_names;
using nlohmann::json;

json lockout_json(const FlightPhaseMachine& fsm, const ComplianceReport& report) {
  const LockoutState& l = fsm.lockout();
  return {{"active", l.active},
          {"reason", to_string(l.reason)},
          {"crew_demand", to_string(fsm.crew_demand())},
          {"seq", l.seq},
          {"since_ms", l.since_ms},
          {"seats", report.seats},
          {"acknowledged", report.acknowledged},
          {"compliant", report.compliant},
          {"all_compliant", report.all_compliant()},
          {"longest_pending_ms", report.longest_pending_ms}};
}

json cabin_json(const CabinPressureEstimate& estimate, const DepressurizationState& d) {
  json cabin = {{"pressure_valid", estimate.valid},
                {"seats_used", estimate.seats_used},
                {"seats_rejected", estimate.seats_rejected},
                {"depressurized", d.latched},
                {"depressurization_cause", to_string(d.cause)}};
  if (estimate.valid) {
    cabin["pressure_kpa"] = estimate.pressure_kpa;
    cabin["altitude_ft"] = estimate.altitude_ft;
    cabin["climb_fpm"] = d.climb_rate_fpm;
  }
  return cabin;
}

json alarms_json(const std::map<std::uint32_t, HubAlarm>& alarms) {
  json out = json::array();
  for (const auto& [bit, alarm] : alarms) {
    out.push_back(
        {{"alarm", alarm_name(bit)}, {"cause", alarm.cause}, {"since_ms", alarm.since_ms}});
  }
  return out;
}

json counters_json(const HubCounters& c, std::size_t pending_writes) {
  json counters = {{"statuses", c.statuses},
                   {"records", c.records},
                   {"results", c.results},
                   {"rejected", c.rejected},
                   {"records_stored", c.records_stored},
                   {"records_duplicate", c.records_duplicate},
                   {"records_refused", c.records_refused},
                   {"calibrations", c.calibrations},
                   {"calibrations_stored", c.calibrations_stored},
                   {"calibrations_duplicate", c.calibrations_duplicate},
                   {"calibrations_refused", c.calibrations_refused},
                   {"calibration_requests", c.calibration_requests},
                   {"seat_units", c.seat_units},
                   {"units_installed", c.units_installed},
                   {"calibrations_restored", c.calibrations_restored},
                   {"write_retries", c.write_retries},
                   {"write_failures", c.write_failures},
                   {"unknown_seat", c.unknown_seat},
                   {"records_deferred", c.records_deferred},
                   {"writes_dropped", c.writes_dropped},
                   {"pending_writes", pending_writes}};
  if (!c.last_rejection.empty()) counters["last_rejection"] = c.last_rejection;
  return counters;
}

// A seat known only from the seats table, or registered by a record before its first status.
void add_unheard(json& s, const SeatCompliance* c) {
  s["heard"] = false;
  s["silent"] = true;
  s["compliant"] = false;
  s["acknowledged"] = false;
  s["pending_ms"] = c != nullptr ? c->pending_ms : TimeMs{0};
}

void add_heard(json& s, const cabin::SeatStatus& st, const SeatCompliance* c, TimeMs heard_ago_ms) {
  s["heard"] = true;
  s["mode"] = detail::mode_name(st.mode());
  s["silent"] = c != nullptr && c->silent;
  s["acknowledged"] = c != nullptr && c->acknowledged;
  s["compliant"] = c != nullptr && c->compliant;
  s["pending_ms"] = c != nullptr ? c->pending_ms : TimeMs{0};
  if (c != nullptr && c->ack_latency_ms) s["ack_latency_ms"] = *c->ack_latency_ms;
  s["acked_lockout_seq"] = st.acked_lockout_seq();
  s["faults"] = fault_names(st.faults());
  s["latched_faults"] = fault_names(st.latched_faults());
  s["passenger"] = st.passenger_id().to_string();
  s["occupied"] = st.occupied();
  s["last_heard_ms_ago"] = heard_ago_ms;
  if (st.seat_cabin_pressure_valid()) s["cabin_pressure_kpa"] = st.seat_cabin_pressure_kpa();
}

}  // namespace

json Hub::status(TimeMs now_ms) const {
  std::map<std::string, SeatCompliance, std::less<>> compliance;
  for (SeatCompliance& c : compliance_.seats(now_ms)) compliance.emplace(c.seat_id, std::move(c));
  const std::vector<std::string> drifting = aggregator_.drifting_seats();
  std::set<std::string, SeatOrder> ids;
  for (const auto& [id, seat] : seats_) ids.insert(id);
  for (const std::string& id : seats_in_db_) ids.insert(id);
  json seats = json::array();
  for (const std::string& id : ids) {
    const auto c = compliance.find(id);
    const bool drifts = std::find(drifting.begin(), drifting.end(), id) != drifting.end();
    seats.push_back(seat_json(id, c == compliance.end() ? nullptr : &c->second, drifts, now_ms));
  }
  return {{"hub_time_ms", now_ms},
          {"phase", to_string(fsm_.phase())},
          {"phase_since_ms", fsm_.phase_since_ms()},
          {"lockout", lockout_json(fsm_, compliance_.report(now_ms))},
          {"cabin", cabin_json(estimate_, depressurization_.state())},
          {"alarms", alarms_json(alarms_)},
          {"seats", seats},
          {"counters", counters_json(counters_, writes_.size())}};
}

json Hub::seat_json(const std::string& seat_id, const SeatCompliance* compliance, bool drifting,
                    TimeMs now_ms) const {
  json s = {{"seat", seat_id}};
  auto it = seats_.find(seat_id);
  const SeatEntry* seat = it == seats_.end() ? nullptr : &it->second;
  if (seat == nullptr || !seat->last) {
    add_unheard(s, compliance);
  } else {
    add_heard(s, *seat->last, compliance, now_ms - seat->last_ms);
  }
  s["drifting"] = drifting;
  const auto unit = units_.find(seat_id);
  s["unit"] = unit != units_.end() ? json(unit->second) : json(nullptr);
  if (seat == nullptr) return s;
  s["assigned_passenger"] = seat->assigned_passenger;
  if (const auto& last = seat->last_command) {
    json cmd = {{"command_id", last->command_id},
                {"kind", command_name(last->kind)},
                {"issued_ms", last->issued_ms}};
    if (last->ok) {
      cmd["ok"] = *last->ok;
      cmd["message"] = last->message;
    }
    s["last_command"] = cmd;
  }
  return s;
}

}  // namespace cabin_hub
