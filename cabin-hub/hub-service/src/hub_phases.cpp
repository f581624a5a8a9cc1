// Flight phases and lockouts: the state a restarted hub goes on from, the crew's phase and
// lockout requests, and each seat's acknowledgement of the lockout it was sent.
#include <algorithm>
#include <utility>

#include "hub_service/hub_service.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;
using detail::failure;
using detail::kHubActor;

constexpr std::string_view kLastDetailSql =
    "SELECT detail FROM audit_log WHERE kind = ?1 ORDER BY audit_id DESC LIMIT 1";

// The detail of the newest audit entry of this kind; null when there is none or it is
// unreadable (a fresh database: the hub starts boarding, no lockout).
json last_detail(storage::CabinStore& store, std::string_view kind) {
  auto stmt = store.database().cached(kLastDetailSql);
  if (!stmt.ok()) return json();
  (*stmt)->bind(1, kind);
  auto row = (*stmt)->step();
  if (!row.ok() || !*row) return json();
  return json::parse((*stmt)->column_text(0), nullptr, false);
}

struct RestoredFlight {
  FlightPhase phase = FlightPhase::kBoarding;
  LockoutReason crew = LockoutReason::kNone;
  std::uint32_t seq = 0;
};

// The last phase, crew lockout and lockout seq in the audit trail.
RestoredFlight read_restored_flight(storage::CabinStore& store) {
  RestoredFlight out;
  const json phase = last_detail(store, storage::audit_kind::kPhase);
  if (phase.is_object() && phase.contains("to") && phase["to"].is_string()) {
    out.phase = parse_flight_phase(phase["to"].get<std::string>()).value_or(out.phase);
  }
  const json lockout = last_detail(store, storage::audit_kind::kLockout);
  if (lockout.is_object()) {
    if (lockout.contains("seq") && lockout["seq"].is_number_unsigned()) {
      out.seq = lockout["seq"].get<std::uint32_t>();
    }
    if (lockout.contains("crew") && lockout["crew"].is_string()) {
      out.crew =
          parse_lockout_reason(lockout["crew"].get<std::string>()).value_or(LockoutReason::kNone);
    }
  }
  return out;
}

// The crew may write "take-off", "taxi-out" or "take_off" for takeoff and taxi_out.
std::optional<FlightPhase> parse_requested_phase(std::string_view phase) {
  std::string name(phase);
  std::replace(name.begin(), name.end(), '-', '_');
  if (name == "take_off") name = "takeoff";
  return parse_flight_phase(name);
}

// The phases the machine allows after `from`, for a refusal: "taxi_out, deboarding".
std::string allowed_after(FlightPhase from) {
  std::string allowed;
  for (std::size_t i = 0; i < kFlightPhaseCount; ++i) {
    const auto next = static_cast<FlightPhase>(i);
    if (next != from && FlightPhaseMachine::transition_allowed(from, next)) {
      allowed += (allowed.empty() ? "" : ", ") + std::string(to_string(next));
    }
  }
  return allowed;
}

json lockout_json(const LockoutState& l) {
  return {{"active", l.active}, {"reason", to_string(l.reason)}, {"seq", l.seq}};
}

// The saved state wins over the trail, which is written behind publishing and may lag it.
RestoredFlight choose_restored(const RestoredFlight& trail, const FlightRestore& restore) {
  RestoredFlight out = trail;
  if (restore.saved) {
    out.phase = restore.saved->phase;
    out.crew = restore.saved->crew;
    out.seq = std::max(trail.seq, restore.saved->lockout_seq);
  } else if (restore.saved_damaged && out.crew == LockoutReason::kNone) {
    out.crew = LockoutReason::kCrew;  // unsure what the seats were told: keep them locked out
  }
  return out;
}

}  // namespace

HubOutput Hub::start(TimeMs now_ms, const FlightRestore& restore) {
  if (auto seats = store_.seats(); seats.ok()) {
    for (const storage::Seat& s : *seats) seats_in_db_.insert(s.seat_id);
  } else {
    log(Level::kError, "seats_unreadable", {{"error", seats.error().message}});
  }
  load_installations();
  const RestoredFlight restored = choose_restored(read_restored_flight(store_), restore);
  fsm_ = FlightPhaseMachine(config_.phases, restored.phase, now_ms, restored.seq);
  if (restored.crew != LockoutReason::kNone) (void)fsm_.crew_lockout(restored.crew, now_ms);
  log(Level::kInfo, "hub_started",
      {{"phase", to_string(restored.phase)},
       {"crew_lockout", to_string(restored.crew)},
       {"lockout_seq", fsm_.lockout().seq},
       {"restored_from", restore.saved           ? "state_file"
                         : restore.saved_damaged ? "audit_log_state_file_damaged"
                                                 : "audit_log"},
       {"known_seats", seats_in_db_.size()},
       {"db", store_.path()}});
  // The restored machine starts at a new lockout seq, which every seat must acknowledge.
  lockout_changed(kHubActor, now_ms);
  HubOutput out;
  flush(now_ms, out, true);
  out.states.push_back(make_state(now_ms));
  return out;
}

FlightState Hub::flight_state() const {
  const LockoutState& l = fsm_.lockout();
  return FlightState{.phase = fsm_.phase(),
                     .crew = fsm_.crew_demand(),
                     .lockout_seq = l.seq,
                     .lockout_active = l.active,
                     .lockout_reason = l.reason};
}

void Hub::lockout_changed(std::string_view actor, TimeMs now_ms) {
  const LockoutState& l = fsm_.lockout();
  compliance_.on_lockout(l.seq, l.active, now_ms);
  lockout_complete_logged_ = false;
  log(Level::kInfo, "lockout",
      {{"active", l.active},
       {"reason", to_string(l.reason)},
       {"seq", l.seq},
       {"by", std::string(actor)}});
  audit(now_ms, actor, storage::audit_kind::kLockout, std::nullopt,
        {{"seq", l.seq},
         {"active", l.active},
         {"reason", to_string(l.reason)},
         {"crew", to_string(fsm_.crew_demand())}});
}

// Audited once per seat and lockout seq; while locked, only with the compressor off.
void Hub::note_lockout_ack(SeatEntry& seat, const std::string& seat_id,
                           const cabin::SeatStatus& status, TimeMs now_ms) {
  const LockoutState& lockout = fsm_.lockout();
  if (status.acked_lockout_seq() < lockout.seq || seat.audited_ack_seq >= lockout.seq) return;
  if (lockout.active && !status.compressor_off()) return;
  seat.audited_ack_seq = lockout.seq;
  audit(now_ms, "seat:" + seat_id, storage::audit_kind::kAck, seat_id,
        {{"lockout_seq", lockout.seq},
         {"active", lockout.active},
         {"latency_ms", now_ms - lockout.since_ms},
         {"compliant", status.lockout_compliant()}});
}

// The moment the whole cabin complies with an active lockout is logged and audited, once.
void Hub::check_lockout_complied(TimeMs now_ms) {
  const LockoutState& lockout = fsm_.lockout();
  if (!lockout.active || lockout_complete_logged_) return;
  const ComplianceReport report = compliance_.report(now_ms);
  if (!report.all_compliant()) return;
  lockout_complete_logged_ = true;
  log(Level::kInfo, "lockout_complied",
      {{"lockout_seq", lockout.seq},
       {"seats", report.seats},
       {"after_ms", now_ms - lockout.since_ms}});
  audit(now_ms, kHubActor, storage::audit_kind::kLockout, std::nullopt,
        {{"seq", lockout.seq},
         {"active", true},
         {"reason", to_string(lockout.reason)},
         {"crew", to_string(fsm_.crew_demand())},
         {"all_compliant", report.seats},
         {"after_ms", now_ms - lockout.since_ms}});
}

Reply Hub::request_phase(std::string_view phase, std::string_view actor, TimeMs now_ms) {
  const std::optional<FlightPhase> to = parse_requested_phase(phase);
  if (!to) {
    return failure(RequestError::kBadRequest,
                   "unknown phase '" + std::string(phase) +
                       "' (boarding, taxi_out, takeoff, climb, cruise, descent, approach, "
                       "landing, taxi_in, deboarding)");
  }
  const FlightPhase from = fsm_.phase();
  const std::uint32_t seq = fsm_.lockout().seq;
  if (Outcome o = fsm_.transition(*to, now_ms); !o) {
    const std::string allowed = allowed_after(from);
    return failure(RequestError::kRefused,
                   o.error + (allowed.empty() ? ""
                                              : " (from " + std::string(to_string(from)) + ": " +
                                                    allowed + ")"));
  }
  Reply reply;
  if (fsm_.lockout().seq != seq) lockout_changed(actor, now_ms);
  audit(now_ms, actor, storage::audit_kind::kPhase, std::nullopt,
        {{"from", to_string(from)}, {"to", to_string(*to)}, {"lockout_seq", fsm_.lockout().seq}});
  log(Level::kInfo, "phase",
      {{"from", to_string(from)}, {"to", to_string(*to)}, {"by", std::string(actor)}});
  if (*to == FlightPhase::kDeboarding) deboard(actor, now_ms);
  reply.result = {{"from", to_string(from)},
                  {"phase", to_string(*to)},
                  {"lockout", lockout_json(fsm_.lockout())}};
  if (*to == FlightPhase::kDeboarding) clear_all_passengers(actor, now_ms, reply);
  flush(now_ms, reply.output, false);
  maybe_publish(now_ms, reply.output);
  return reply;
}

// At deboarding every seat heard from is told to forget its passenger; the reply names no single
// command.
void Hub::clear_all_passengers(std::string_view actor, TimeMs now_ms, Reply& reply) {
  for (auto& [id, seat] : seats_) {
    if (!seat.last) continue;
    send(new_command(id, cabin::CMD_CLEAR_PASSENGER, now_ms), actor, now_ms, reply);
  }
  reply.result.erase("command_id");
}

Reply Hub::request_lockout(bool on, std::string_view reason, std::string_view actor,
                           TimeMs now_ms) {
  const std::uint32_t seq = fsm_.lockout().seq;
  if (on) {
    const std::optional<LockoutReason> r = parse_lockout_reason(reason);
    if (!r || (*r != LockoutReason::kTurbulence && *r != LockoutReason::kEmergency &&
               *r != LockoutReason::kCrew)) {
      return failure(RequestError::kBadRequest,
                     "lockout reason '" + std::string(reason) +
                         "' is not one the crew can give (turbulence, emergency, crew)");
    }
    if (Outcome o = fsm_.crew_lockout(*r, now_ms); !o) {
      return failure(RequestError::kBadRequest, o.error);
    }
  } else if (Outcome o = fsm_.crew_release(now_ms); !o) {
    return failure(RequestError::kRefused, o.error);
  }
  Reply reply;
  const LockoutState& l = fsm_.lockout();
  if (l.seq != seq) lockout_changed(actor, now_ms);
  reply.result = lockout_json(l);
  reply.result["changed"] = l.seq != seq;
  reply.result["phase"] = to_string(fsm_.phase());
  if (!on && l.active) {
    reply.result["note"] = "the " + std::string(to_string(fsm_.phase())) +
                           " phase keeps its own lockout (" + std::string(to_string(l.reason)) +
                           ")";
  }
  flush(now_ms, reply.output, false);
  maybe_publish(now_ms, reply.output);
  return reply;
}

}  // namespace cabin_hub
