// The safety supervisor as narrated timelines with time passed in: each rule, its priority, its
// latch and reset, and the cause it logs.
#include "safety/safety_supervisor.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <new>

using namespace safety;

namespace {

constexpr ActuatorCommand kInflate{kInlet | kFill[0] | kFill[1], 12};
constexpr ActuatorCommand kClosed{0, 0};
constexpr ActuatorCommand kVentAll{kVentBoth, 0};

// A seat in cruise with fresh data, lockout released, empty air-springs.
SafetyInputs cruise(std::int64_t now_ms) {
  SafetyInputs in;
  in.now_ms = now_ms;
  in.mat_frame_ms = now_ms;
  in.pneumatic_ms = now_ms;
  in.cabin_pressure_kpa = 78.0;
  in.supply_volts = 20.0;
  in.lockout = {.known = true, .active = false, .reason = LockoutReason::kNone, .seq = 4};
  return in;
}

// Moves the inputs to time t with data just received.
void at(SafetyInputs& in, std::int64_t t) {
  in.now_ms = t;
  in.mat_frame_ms = t;
  in.pneumatic_ms = t;
}

// Runs the supervisor every 40 ms from `from` to `to` with inputs made by `make`.
template <typename Make>
const SafetyDecision& run(SafetySupervisor& s, std::int64_t from, std::int64_t to,
                          const ActuatorCommand& request, Make make) {
  const SafetyDecision* d = nullptr;
  for (std::int64_t t = from; t <= to; t += 40) d = &s.update(make(t), request);
  return *d;
}

bool logged(const SafetyDecision& d, const std::string& text) {
  for (const auto& e : d.events) {
    if (e.cause.find(text) != std::string::npos) return true;
  }
  return false;
}

}  // namespace

TEST(SafetySupervisor, PassesTheControllersRequestInNormalCruise) {
  SafetySupervisor s{SafetyConfig{}};
  const auto& d = s.update(cruise(0), kInflate);
  EXPECT_EQ(d.state, SafetyState::kNormal);
  EXPECT_EQ(d.command, kInflate);
  EXPECT_TRUE(d.adjustments_allowed);
}

TEST(SafetySupervisor, StartsLockedUntilTheLockoutStateIsKnown) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.lockout.known = false;  // start-up: no word from the hub yet
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kLockout);
  EXPECT_EQ(d.command.compressor_volts, 0);
  EXPECT_FALSE(d.adjustments_allowed);
  EXPECT_FALSE(d.acked_lockout_seq.has_value());
  EXPECT_TRUE(d.faults & kFaultLockoutUnknown);
  // The hub speaks: lockout released -> normal.
  EXPECT_EQ(s.update(cruise(40), kInflate).state, SafetyState::kNormal);
}

TEST(SafetySupervisor, DepressurizationVentsStopsTheCompressorAndLatchesUntilReset) {
  SafetySupervisor s{SafetyConfig{}};
  s.update(cruise(0), kInflate);
  // t = 40 ms: the cabin falls below 55.2 kPa.
  SafetyInputs in = cruise(40);
  in.cabin_pressure_kpa = 55.0;
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kDepressurized);
  EXPECT_EQ(d.command, kVentAll);
  EXPECT_TRUE(logged(d, "cabin pressure 55.00 kPa below 55.2 kPa"));
  // The cabin recovers but the latch holds...
  EXPECT_EQ(s.update(cruise(80), kInflate).state, SafetyState::kDepressurized);
  // ...a reset while the cabin is still low is refused...
  in = cruise(120);
  in.cabin_pressure_kpa = 58.0;
  in.reset_requested = true;
  const auto& refused = s.update(in, kInflate);
  EXPECT_EQ(refused.state, SafetyState::kDepressurized);
  EXPECT_TRUE(logged(refused, "reset refused"));
  // ...and accepted once it is back.
  in = cruise(160);
  in.reset_requested = true;
  EXPECT_EQ(s.update(in, kInflate).state, SafetyState::kNormal);
}

TEST(SafetySupervisor, OvervoltageTurnsEverythingOffEvenWhileDepressurized) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.cabin_pressure_kpa = 50.0;
  s.update(in, kInflate);
  at(in, 40);
  in.supply_volts = 23.4;
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kOvervoltage);
  EXPECT_EQ(d.command, kClosed);  // no power to the valves either
  EXPECT_TRUE(logged(d, "supply 23.40 V above 23.0 V"));
  // Latched: the supply recovers, still off until a reset.
  EXPECT_EQ(s.update(cruise(80), kInflate).state, SafetyState::kOvervoltage);
  SafetyInputs reset = cruise(120);
  reset.reset_requested = true;
  // Depressurization is still latched too; both clear on this reset (cabin is 78 kPa again).
  EXPECT_EQ(s.update(reset, kInflate).state, SafetyState::kNormal);
}

TEST(SafetySupervisor, ANanSupplyReadingIsTreatedAsOvervoltage) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.supply_volts = std::nan("");
  EXPECT_EQ(s.update(in, kInflate).state, SafetyState::kOvervoltage);
}

TEST(SafetySupervisor, VentsAnAirSpringAboveSixKpaAndOnlyThatOne) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.air_spring_gauge_kpa = {6.2, 3.0};
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kNormal);
  EXPECT_TRUE(d.command.valves & kVent[0]);
  EXPECT_FALSE(d.command.valves & kFill[0]);
  EXPECT_TRUE(d.command.valves & kFill[1]);  // the other keeps filling
  EXPECT_EQ(d.command.compressor_volts, 12);
  // Hysteresis: at 5.8 kPa it keeps venting; below 5.5 filling is allowed again.
  at(in, 40);
  in.air_spring_gauge_kpa = {5.8, 3.0};
  EXPECT_TRUE(s.update(in, kInflate).command.valves & kVent[0]);
  at(in, 80);
  in.air_spring_gauge_kpa = {5.4, 3.0};
  EXPECT_EQ(s.update(in, kInflate).command, kInflate);
}

TEST(SafetySupervisor, StaleMatDataStopsTheCompressorAndClosesTheValvesWithinOnePeriod) {
  SafetySupervisor s{SafetyConfig{}};
  s.update(cruise(0), kInflate);
  // The last mat frame arrived at t = 0; at t = 240 ms (> 200 ms) the data is stale.
  SafetyInputs in = cruise(240);
  in.mat_frame_ms = 0;
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kStaleData);
  EXPECT_EQ(d.command, kClosed);
  EXPECT_TRUE(logged(d, "no mat frame for 240 ms"));
  // Fresh again: back to normal, not latched.
  EXPECT_EQ(s.update(cruise(280), kInflate).state, SafetyState::kNormal);
}

TEST(SafetySupervisor, StalePneumaticsAlsoMeansTheCabinPressureIsUnknownNotLow) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(1000);
  in.pneumatic_ms = 0;
  in.cabin_pressure_kpa = 0.0;  // a dead sensor would read this
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kStaleData);
  EXPECT_FALSE(d.faults & kFaultDepressurization);
}

TEST(SafetySupervisor, ABoardThatStopsApplyingCommandsIsTreatedAsSilent) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.last_sent_command_seq = 10;
  in.board_applied_command_seq = 10;
  s.update(in, kInflate);
  // From t = 40 the board keeps echoing 10 while we send 11, 12, ...
  const auto& d = run(s, 40, 640, kInflate, [](std::int64_t t) {
    SafetyInputs x = cruise(t);
    x.last_sent_command_seq = static_cast<std::uint16_t>(10 + t / 40);
    x.board_applied_command_seq = 10;
    return x;
  });
  EXPECT_EQ(d.state, SafetyState::kStaleData);
  EXPECT_TRUE(d.faults & kFaultBoardNotAnswering);
  EXPECT_EQ(d.command, kClosed);
}

TEST(SafetySupervisor, EmergencyStopVentsAndLatchesUntilReleasedAndReset) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.emergency_stop = true;
  EXPECT_EQ(s.update(in, kInflate).command, kVentAll);
  in = cruise(40);
  in.emergency_stop = true;
  in.reset_requested = true;  // still pressed: refused
  EXPECT_EQ(s.update(in, kInflate).state, SafetyState::kEmergencyStop);
  EXPECT_EQ(s.update(cruise(80), kInflate).state, SafetyState::kEmergencyStop);  // released
  in = cruise(120);
  in.reset_requested = true;
  EXPECT_EQ(s.update(in, kInflate).state, SafetyState::kNormal);
}

TEST(SafetySupervisor, LockoutIgnoresTheControllerVentsToTheTtlStateAndThenReportsCompliance) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.air_spring_gauge_kpa = {3.0, 2.0};
  s.update(in, kInflate);
  // t = 40: the hub broadcasts a take-off lockout, seq 5.
  in = cruise(40);
  in.air_spring_gauge_kpa = {3.0, 2.0};
  in.lockout = {.known = true, .active = true, .reason = LockoutReason::kTakeoff, .seq = 5};
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kLockout);
  EXPECT_EQ(d.command, kVentAll);  // compressor stopped in this very command
  EXPECT_EQ(d.acked_lockout_seq, 5u);
  EXPECT_FALSE(d.lockout_compliant);  // not yet at the take-off/landing state
  EXPECT_FALSE(d.adjustments_allowed);
  EXPECT_TRUE(logged(d, "lockout takeoff (seq 5)"));
  // Air-spring 1 is empty first: only air-spring 2 still vents.
  at(in, 1040);
  in.air_spring_gauge_kpa = {0.2, 0.9};
  EXPECT_EQ(s.update(in, kInflate).command, (ActuatorCommand{kVent[1], 0}));
  // Both empty: valves closed, compliant.
  at(in, 2040);
  in.air_spring_gauge_kpa = {0.1, 0.2};
  const auto& done = s.update(in, kInflate);
  EXPECT_EQ(done.command, kClosed);
  EXPECT_TRUE(done.lockout_compliant);
  // Released (seq 6): the controller is back.
  in = cruise(2080);
  in.lockout.seq = 6;
  const auto& released = s.update(in, kInflate);
  EXPECT_EQ(released.command, kInflate);
  EXPECT_EQ(released.acked_lockout_seq, 6u);
}

TEST(SafetySupervisor, CompressorRunningWithNoRiseDegradesToSafeModeAndReports) {
  SafetySupervisor s{SafetyConfig{}};
  // The controller inflates for 10 s but the pressure stays at 1.0 kPa (pump or hose failed):
  // less than 0.1 kPa of rise in the 8 s window.
  const auto& d = run(s, 0, 10000, kInflate, [](std::int64_t t) {
    SafetyInputs x = cruise(t);
    x.air_spring_gauge_kpa = {1.0, 1.0};
    return x;
  });
  EXPECT_EQ(d.state, SafetyState::kFaultSafe);
  EXPECT_TRUE(d.faults & kFaultFillNoRise1);
  EXPECT_EQ(d.command, kVentAll);
}

TEST(SafetySupervisor, TheChecksJudgeWhatTheBoardAppliesWhenTheLinkCannotSayTheDecision) {
  // Thesis link: the decision fills both, but vent goes first on the wire ("01" vents both), so
  // the air-springs fall. Judged on what the board does, that is no pump failure.
  SafetySupervisor s{SafetyConfig{}};
  const auto& d = run(s, 0, 10000, kInflate, [](std::int64_t t) {
    SafetyInputs x = cruise(t);
    const double kpa = 2.0 - 0.1 * static_cast<double>(t) / 1000.0;  // venting, 0.1 kPa/s
    x.air_spring_gauge_kpa = {kpa, kpa};
    x.applied_command = ActuatorCommand{kVentBoth, 0};
    return x;
  });
  EXPECT_EQ(d.state, SafetyState::kNormal);
  EXPECT_EQ(d.faults & kFaultFillNoRise1, 0u);
  EXPECT_EQ(d.faults & kFaultFillNoRise2, 0u);
  // And the board really filling with no rise is still a fault.
  SafetySupervisor t{SafetyConfig{}};
  const auto& e = run(t, 0, 10000, ActuatorCommand{}, [](std::int64_t at_ms) {
    SafetyInputs x = cruise(at_ms);
    x.air_spring_gauge_kpa = {1.0, 1.0};
    x.applied_command = kInflate;
    return x;
  });
  EXPECT_TRUE(e.faults & kFaultFillNoRise1);
}

TEST(SafetySupervisor, APressureThatRisesWhileFillingRaisesNoFault) {
  SafetySupervisor s{SafetyConfig{}};
  const auto& d = run(s, 0, 5000, kInflate, [](std::int64_t t) {
    SafetyInputs x = cruise(t);
    const double kpa = 0.5 + 0.8 * static_cast<double>(t) / 1000.0;  // 0.8 kPa/s
    x.air_spring_gauge_kpa = {kpa, kpa};
    return x;
  });
  EXPECT_EQ(d.state, SafetyState::kNormal);
  EXPECT_EQ(d.faults, 0u);
}

TEST(SafetySupervisor, AStuckPressureReadingWhileVentingIsAFault) {
  SafetySupervisor s{SafetyConfig{}};
  const auto& d = run(s, 0, 11000, kVentAll, [](std::int64_t t) {
    SafetyInputs x = cruise(t);
    x.air_spring_gauge_kpa = {4.0, 0.0};  // vent open, reading frozen at 4 kPa
    return x;
  });
  EXPECT_TRUE(d.faults & kFaultVentNoFall1);
  EXPECT_EQ(d.state, SafetyState::kFaultSafe);
}

TEST(SafetySupervisor, AnAirSpringLosingPressureWithItsValvesClosedIsALeak) {
  SafetySupervisor s{SafetyConfig{}};
  const auto& d = run(s, 0, 11000, kClosed, [](std::int64_t t) {
    SafetyInputs x = cruise(t);
    x.air_spring_gauge_kpa = {3.0, 3.0 - 0.1 * static_cast<double>(t) / 1000.0};  // 0.1 kPa/s
    return x;
  });
  EXPECT_TRUE(d.faults & kFaultLeak2);
  EXPECT_FALSE(d.faults & kFaultLeak1);
  EXPECT_TRUE(logged(d, "air-spring 2 lost") || d.state == SafetyState::kFaultSafe);
}

TEST(SafetySupervisor, ActuatorFaultsClearOnResetAndAreDetectedAgainIfStillThere) {
  SafetySupervisor s{SafetyConfig{}};
  const auto stuck = [](std::int64_t t) {
    SafetyInputs x = cruise(t);
    x.air_spring_gauge_kpa = {1.0, 1.0};
    return x;
  };
  run(s, 0, 10000, kInflate, stuck);
  SafetyInputs reset = stuck(10040);
  reset.reset_requested = true;
  EXPECT_EQ(s.update(reset, kInflate).state, SafetyState::kNormal);
  EXPECT_EQ(run(s, 10080, 20000, kInflate, stuck).state, SafetyState::kFaultSafe);
}

TEST(SafetySupervisor, CompressorDutyLimitStopsARunawayLoopAfterThirtySecondsThenLetsItRest) {
  SafetySupervisor s{SafetyConfig{}};
  // A stuck loop asks for the compressor forever; pressure rises slowly, so no fill fault.
  const auto rising = [](std::int64_t t) {
    SafetyInputs x = cruise(t);
    const double kpa = 0.5 + 0.05 * static_cast<double>(t) / 1000.0;  // stays below 6 kPa
    x.air_spring_gauge_kpa = {kpa, kpa};
    return x;
  };
  EXPECT_EQ(run(s, 0, 29000, kInflate, rising).command.compressor_volts, 12);
  const auto& d = run(s, 29040, 31000, kInflate, rising);
  EXPECT_EQ(d.command.compressor_volts, 0);
  EXPECT_TRUE(d.faults & kFaultDutyLimit);
  // Still resting 20 s later; allowed again after the 30 s rest.
  EXPECT_EQ(run(s, 31040, 51000, kInflate, rising).command.compressor_volts, 0);
  EXPECT_EQ(run(s, 51040, 62000, kInflate, rising).command.compressor_volts, 12);
}

TEST(SafetySupervisor, CorrectsARequestThatFillsAndVentsTheSameAirSpring) {
  SafetySupervisor s{SafetyConfig{}};
  const ActuatorCommand bad{kInlet | kFill[0] | kVent[0], 20};
  const auto& d = s.update(cruise(0), bad);
  EXPECT_FALSE(d.command.valves & kFill[0]);
  EXPECT_EQ(d.command.compressor_volts, 0);  // no fill path left
  EXPECT_TRUE(d.faults & kFaultRequestInvalid);
}

TEST(SafetySupervisor, LogsEveryTransitionOnceWithItsCause) {
  SafetySupervisor s{SafetyConfig{}};
  EXPECT_EQ(s.update(cruise(0), kClosed).events.size(), 1u);  // lockout -> normal at start
  EXPECT_TRUE(s.update(cruise(40), kClosed).events.empty());
  SafetyInputs in = cruise(80);
  in.supply_volts = 24.0;
  const auto& d = s.update(in, kClosed);
  ASSERT_EQ(d.events.size(), 1u);
  EXPECT_EQ(d.events[0].from, SafetyState::kNormal);
  EXPECT_EQ(d.events[0].to, SafetyState::kOvervoltage);
  EXPECT_EQ(d.events[0].faults_set, static_cast<std::uint32_t>(kFaultOvervoltage));
  EXPECT_FALSE(d.events[0].cause.empty());
}

TEST(SafetyConfig, RejectsLimitsBeyondTheThesisValues) {
  SafetyConfig config;
  config.overpressure_gauge_kpa = 8.0;
  config.overvoltage_v = 30.0;
  EXPECT_EQ(config.validate().size(), 2u);
  EXPECT_THROW(SafetySupervisor{config}, std::invalid_argument);
}

namespace {
std::size_t g_allocations = 0;
}  // namespace
void* operator new(std::size_t size) {
  ++g_allocations;
  if (void* p = std::malloc(size)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }

TEST(SafetySupervisor, AllocatesNothingPerUpdateInTheSteadyState) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs locked = cruise(0);
  locked.lockout.known = false;  // a steady fault (lockout unknown) must not allocate either
  s.update(locked, kInflate);
  s.update(cruise(40), kInflate);
  const std::size_t before = g_allocations;
  for (std::int64_t t = 80; t <= 4000; t += 40) s.update(cruise(t), kInflate);
  EXPECT_EQ(g_allocations, before);
}
