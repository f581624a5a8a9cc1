// The flight-phase machine: a full flight, the irregular paths it allows, the transitions it
// refuses, and the lockout sequence number seats acknowledge.
#include "hub_core/flight_phase.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace cabin_hub {
namespace {

using P = FlightPhase;
using R = LockoutReason;

TEST(FlightPhaseMachine, FullFlightLocksOutInTaxiTakeoffAndLanding) {
  FlightPhaseMachine fsm;
  EXPECT_EQ(fsm.phase(), P::kBoarding);
  EXPECT_FALSE(fsm.lockout().active);
  EXPECT_EQ(fsm.lockout().seq, 1u);  // the machine's first order

  struct Step {
    P phase;
    bool locked;
    R reason;
  };
  const std::vector<Step> flight = {
      {P::kTaxiOut, true, R::kTaxi},     {P::kTakeoff, true, R::kTakeoff},
      {P::kClimb, false, R::kNone},      {P::kCruise, false, R::kNone},
      {P::kDescent, false, R::kNone},    {P::kApproach, false, R::kNone},
      {P::kLanding, true, R::kLanding},  {P::kTaxiIn, true, R::kTaxi},
      {P::kDeboarding, false, R::kNone}, {P::kBoarding, false, R::kNone},
  };
  TimeMs t = 0;
  for (const Step& step : flight) {
    t += 60'000;
    const Outcome o = fsm.transition(step.phase, t);
    ASSERT_TRUE(o.ok) << to_string(step.phase) << ": " << o.error;
    EXPECT_EQ(fsm.phase(), step.phase);
    EXPECT_EQ(fsm.phase_since_ms(), t);
    EXPECT_EQ(fsm.lockout().active, step.locked) << to_string(step.phase);
    EXPECT_EQ(fsm.lockout().reason, step.reason) << to_string(step.phase);
  }
  // seq: 1 at start; on (taxi) 2, takeoff 3, off in climb 4, landing 5, taxi 6, off 7.
  EXPECT_EQ(fsm.lockout().seq, 7u);
}

TEST(FlightPhaseMachine, IllegalTransitionsAreRefusedWithAReason) {
  FlightPhaseMachine fsm;
  Outcome o = fsm.transition(P::kCruise, 0);
  EXPECT_FALSE(o.ok);
  EXPECT_EQ(o.error, "transition boarding -> cruise is not allowed");
  EXPECT_EQ(fsm.phase(), P::kBoarding);
  EXPECT_EQ(fsm.lockout().seq, 1u);  // nothing changed

  EXPECT_FALSE(fsm.transition(P::kBoarding, 0).ok);  // already there
  ASSERT_TRUE(fsm.transition(P::kTaxiOut, 0).ok);
  ASSERT_TRUE(fsm.transition(P::kTakeoff, 0).ok);
  ASSERT_TRUE(fsm.transition(P::kClimb, 0).ok);
  ASSERT_TRUE(fsm.transition(P::kCruise, 0).ok);
  EXPECT_FALSE(fsm.transition(P::kDeboarding, 0).ok);  // not from the air
  EXPECT_FALSE(fsm.transition(P::kLanding, 0).ok);     // descent and approach first
  EXPECT_FALSE(fsm.transition(P::kClimb, 0).ok);       // step climbs stay in cruise
  EXPECT_EQ(fsm.phase(), P::kCruise);
}

TEST(FlightPhaseMachine, OnlyTheDocumentedShortcutsAreAllowed) {
  EXPECT_TRUE(FlightPhaseMachine::transition_allowed(P::kApproach, P::kClimb));  // go-around
  EXPECT_TRUE(FlightPhaseMachine::transition_allowed(P::kLanding, P::kClimb));   // balked landing
  EXPECT_TRUE(FlightPhaseMachine::transition_allowed(P::kTakeoff, P::kTaxiIn));  // rejected
  EXPECT_TRUE(FlightPhaseMachine::transition_allowed(P::kTaxiOut, P::kTaxiIn));  // back to stand
  EXPECT_TRUE(FlightPhaseMachine::transition_allowed(P::kClimb, P::kDescent));   // short sector
  EXPECT_TRUE(FlightPhaseMachine::transition_allowed(P::kBoarding, P::kDeboarding));
  int allowed = 0;
  for (std::size_t from = 0; from < kFlightPhaseCount; ++from) {
    for (std::size_t to = 0; to < kFlightPhaseCount; ++to) {
      if (FlightPhaseMachine::transition_allowed(static_cast<P>(from), static_cast<P>(to))) {
        ++allowed;
      }
    }
  }
  EXPECT_EQ(allowed, 9 + 1 + 6);  // forward steps, deboarding -> boarding, six shortcuts
}

TEST(FlightPhaseMachine, RejectedTakeoffKeepsTheCabinLockedForTaxiIn) {
  FlightPhaseMachine fsm;
  ASSERT_TRUE(fsm.transition(P::kTaxiOut, 0).ok);
  ASSERT_TRUE(fsm.transition(P::kTakeoff, 1000).ok);
  const std::uint32_t seq = fsm.lockout().seq;
  ASSERT_TRUE(fsm.transition(P::kTaxiIn, 2000).ok);
  EXPECT_TRUE(fsm.lockout().active);
  EXPECT_EQ(fsm.lockout().reason, R::kTaxi);
  EXPECT_EQ(fsm.lockout().seq, seq + 1);
}

TEST(FlightPhaseMachine, GoAroundReleasesTheLandingLockout) {
  FlightPhaseMachine fsm(FlightPhaseConfig{}, P::kApproach);
  ASSERT_TRUE(fsm.transition(P::kLanding, 0).ok);
  EXPECT_TRUE(fsm.lockout().active);
  ASSERT_TRUE(fsm.transition(P::kClimb, 1000).ok);
  EXPECT_FALSE(fsm.lockout().active);
}

TEST(FlightPhaseMachine, CrewTurbulenceLockoutInCruiseThenRelease) {
  // Cruise, no lockout (seq 1) -> turbulence (seq 2) -> emergency replaces it (seq 3) ->
  // released (seq 4).
  FlightPhaseMachine fsm(FlightPhaseConfig{}, P::kCruise);
  ASSERT_TRUE(fsm.crew_lockout(R::kTurbulence, 1000).ok);
  EXPECT_TRUE(fsm.lockout().active);
  EXPECT_EQ(fsm.lockout().reason, R::kTurbulence);
  EXPECT_EQ(fsm.lockout().seq, 2u);
  EXPECT_EQ(fsm.lockout().since_ms, 1000);
  ASSERT_TRUE(fsm.crew_lockout(R::kEmergency, 2000).ok);
  EXPECT_EQ(fsm.lockout().reason, R::kEmergency);
  EXPECT_EQ(fsm.lockout().seq, 3u);
  ASSERT_TRUE(fsm.crew_lockout(R::kEmergency, 2500).ok);
  EXPECT_EQ(fsm.lockout().seq, 3u);  // no change, no bump
  ASSERT_TRUE(fsm.crew_release(3000).ok);
  EXPECT_FALSE(fsm.lockout().active);
  EXPECT_EQ(fsm.lockout().seq, 4u);
  EXPECT_FALSE(fsm.crew_release(4000).ok);  // nothing to release
}

TEST(FlightPhaseMachine, CrewReleaseDuringTaxiFallsBackToTheTaxiLockout) {
  FlightPhaseMachine fsm(FlightPhaseConfig{}, P::kTaxiOut);
  EXPECT_TRUE(fsm.lockout().active);
  ASSERT_TRUE(fsm.crew_lockout(R::kEmergency, 0).ok);
  ASSERT_TRUE(fsm.crew_release(1000).ok);
  EXPECT_TRUE(fsm.lockout().active);
  EXPECT_EQ(fsm.lockout().reason, R::kTaxi);
}

TEST(FlightPhaseMachine, CrewLockoutNeedsACrewReason) {
  FlightPhaseMachine fsm;
  EXPECT_FALSE(fsm.crew_lockout(R::kTakeoff, 0).ok);
  EXPECT_FALSE(fsm.crew_lockout(R::kNone, 0).ok);
  EXPECT_FALSE(fsm.lockout().active);
}

TEST(FlightPhaseMachine, RestartedHubContinuesTheSequence) {
  FlightPhaseMachine fsm(FlightPhaseConfig{}, P::kCruise, 0, /*initial_lockout_seq=*/41);
  EXPECT_EQ(fsm.lockout().seq, 42u);
}

TEST(FlightPhaseMachine, PhaseLockoutsAreConfigurable) {
  FlightPhaseConfig config;
  config.phase_lockout[static_cast<std::size_t>(P::kApproach)] = true;
  FlightPhaseMachine fsm(config, P::kDescent);
  ASSERT_TRUE(fsm.transition(P::kApproach, 0).ok);
  EXPECT_TRUE(fsm.lockout().active);
}

TEST(FlightPhaseNames, RoundTrip) {
  for (std::size_t i = 0; i < kFlightPhaseCount; ++i) {
    const P p = static_cast<P>(i);
    EXPECT_EQ(parse_flight_phase(to_string(p)), p);
  }
  EXPECT_EQ(parse_lockout_reason("turbulence"), R::kTurbulence);
  EXPECT_FALSE(parse_flight_phase("hover").has_value());
}

}  // namespace
}  // namespace cabin_hub
