// The flight-phase state machine and the cabin lockout it implies.
//
// Phases, in order: boarding, taxi_out, takeoff, climb, cruise, descent, approach, landing,
// taxi_in, deboarding. Allowed transitions:
//   - the next phase in that order, and deboarding -> boarding (the next flight);
//   - go-around: approach -> climb and landing -> climb (a balked landing);
//   - rejected take-off: takeoff -> taxi_in (the aircraft taxis back);
//   - return to stand before take-off: taxi_out -> taxi_in;
//   - a short sector without cruise: climb -> descent;
//   - a flight cancelled at the gate: boarding -> deboarding.
// Anything else is refused with a reason; in particular the crew cannot jump to deboarding from
// the air or from a taxi phase other than taxi_in.
//
// Lockout: automatic in taxi_out and taxi_in (reason taxi), takeoff and landing (the set is
// configurable), and on crew demand (turbulence, emergency, crew). A crew demand overrides the
// phase's reason while it lasts; releasing it falls back to the phase's lockout, if any. Every
// change of the effective lockout (on, off, or a new reason) bumps lockout_seq, which seats echo
// back as acked_lockout_seq.
//
//   cabin_hub::FlightPhaseMachine fsm;
//   fsm.transition(cabin_hub::FlightPhase::kTaxiOut, now_ms);  // lockout: taxi, seq 1
//   fsm.crew_lockout(cabin_hub::LockoutReason::kTurbulence, now_ms);
//   if (auto o = fsm.transition(cabin_hub::FlightPhase::kCruise, now_ms); !o) log(o.error);
#pragma once

#include <array>
#include <cstdint>

#include "hub_core/types.hpp"

namespace cabin_hub {

struct FlightPhaseConfig {
  // Phases with an automatic lockout, indexed by FlightPhase.
  std::array<bool, kFlightPhaseCount> phase_lockout = {false, true,  true, false, false,
                                                       false, false, true, true,  false};
};

struct LockoutState {
  bool active = false;
  LockoutReason reason = LockoutReason::kNone;
  std::uint32_t seq = 0;  // bumps on every change
  TimeMs since_ms = 0;    // when the current (active or released) state began
};

class FlightPhaseMachine {
 public:
  // Starts at lockout seq initial_lockout_seq + 1, so the first state a (re)started hub publishes
  // is a new order that every seat must acknowledge; pass the highest seq seen before (stored, or
  // the largest acked_lockout_seq seats report) so the sequence never goes back.
  explicit FlightPhaseMachine(FlightPhaseConfig config = {},
                              FlightPhase initial = FlightPhase::kBoarding, TimeMs now_ms = 0,
                              std::uint32_t initial_lockout_seq = 0);

  static bool transition_allowed(FlightPhase from, FlightPhase to);

  Outcome transition(FlightPhase to, TimeMs now_ms);
  // reason must be kTurbulence, kEmergency or kCrew.
  Outcome crew_lockout(LockoutReason reason, TimeMs now_ms);
  // Ends a crew demand; refused when there is none. A phase lockout stays.
  Outcome crew_release(TimeMs now_ms);

  FlightPhase phase() const { return phase_; }
  TimeMs phase_since_ms() const { return phase_since_ms_; }
  const LockoutState& lockout() const { return lockout_; }
  LockoutReason crew_demand() const { return crew_demand_; }
  // The lockout reason a phase alone implies (kNone when it has none under this config).
  LockoutReason phase_reason(FlightPhase phase) const;

 private:
  void refresh_lockout(TimeMs now_ms);
  FlightPhaseConfig config_;
  FlightPhase phase_;
  TimeMs phase_since_ms_;
  LockoutReason crew_demand_ = LockoutReason::kNone;
  LockoutState lockout_;
};

}  // namespace cabin_hub
