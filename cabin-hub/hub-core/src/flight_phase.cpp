#include "hub_core/flight_phase.hpp"

#include <string>

namespace cabin_hub {
namespace {

std::size_t index(FlightPhase phase) { return static_cast<std::size_t>(phase); }

}  // namespace

FlightPhaseMachine::FlightPhaseMachine(FlightPhaseConfig config, FlightPhase initial, TimeMs now_ms,
                                       std::uint32_t initial_lockout_seq)
    : config_(config), phase_(initial), phase_since_ms_(now_ms) {
  lockout_.seq = initial_lockout_seq + 1;
  lockout_.reason = phase_reason(initial);
  lockout_.active = lockout_.reason != LockoutReason::kNone;
  lockout_.since_ms = now_ms;
}

bool FlightPhaseMachine::transition_allowed(FlightPhase from, FlightPhase to) {
  using P = FlightPhase;
  if (index(to) == index(from) + 1) return true;
  switch (from) {
    case P::kBoarding:
      return to == P::kDeboarding;  // flight cancelled at the gate
    case P::kTaxiOut:
      return to == P::kTaxiIn;  // return to stand
    case P::kTakeoff:
      return to == P::kTaxiIn;  // rejected take-off
    case P::kClimb:
      return to == P::kDescent;  // short sector without cruise
    case P::kApproach:
    case P::kLanding:
      return to == P::kClimb;  // go-around, balked landing
    case P::kDeboarding:
      return to == P::kBoarding;  // next flight
    default:
      return false;
  }
}

LockoutReason FlightPhaseMachine::phase_reason(FlightPhase phase) const {
  if (!config_.phase_lockout.at(index(phase))) return LockoutReason::kNone;
  switch (phase) {
    case FlightPhase::kTaxiOut:
    case FlightPhase::kTaxiIn:
      return LockoutReason::kTaxi;
    case FlightPhase::kTakeoff:
      return LockoutReason::kTakeoff;
    case FlightPhase::kLanding:
      return LockoutReason::kLanding;
    default:
      return LockoutReason::kCrew;  // a phase the configuration locks without a reason of its own
  }
}

Outcome FlightPhaseMachine::transition(FlightPhase to, TimeMs now_ms) {
  if (to == phase_) {
    return Outcome::failure("already in " + std::string(to_string(to)));
  }
  if (!transition_allowed(phase_, to)) {
    return Outcome::failure("transition " + std::string(to_string(phase_)) + " -> " +
                            std::string(to_string(to)) + " is not allowed");
  }
  phase_ = to;
  phase_since_ms_ = now_ms;
  refresh_lockout(now_ms);
  return Outcome::success();
}

Outcome FlightPhaseMachine::crew_lockout(LockoutReason reason, TimeMs now_ms) {
  if (reason != LockoutReason::kTurbulence && reason != LockoutReason::kEmergency &&
      reason != LockoutReason::kCrew) {
    return Outcome::failure("a crew lockout needs reason turbulence, emergency or crew, not " +
                            std::string(to_string(reason)));
  }
  crew_demand_ = reason;
  refresh_lockout(now_ms);
  return Outcome::success();
}

Outcome FlightPhaseMachine::crew_release(TimeMs now_ms) {
  if (crew_demand_ == LockoutReason::kNone) {
    return Outcome::failure("no crew lockout to release");
  }
  crew_demand_ = LockoutReason::kNone;
  refresh_lockout(now_ms);
  return Outcome::success();
}

void FlightPhaseMachine::refresh_lockout(TimeMs now_ms) {
  const LockoutReason reason =
      crew_demand_ != LockoutReason::kNone ? crew_demand_ : phase_reason(phase_);
  const bool active = reason != LockoutReason::kNone;
  if (active == lockout_.active && reason == lockout_.reason) return;
  lockout_.active = active;
  lockout_.reason = reason;
  ++lockout_.seq;
  lockout_.since_ms = now_ms;
}

}  // namespace cabin_hub
