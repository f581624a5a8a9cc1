// The supervisor and the sensors that can lie: the seat's cabin-pressure sensor out of range or
// stuck, stale pneumatics while the cabin is depressurized, and the faults sensing reports.
#include <gtest/gtest.h>

#include <cmath>

#include "safety/safety_supervisor.hpp"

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

// A cruise whose cabin sensor moves as a live one does: one ADC step (0.13 kPa) up and down.
SafetyInputs live_cruise(std::int64_t t) {
  SafetyInputs in = cruise(t);
  in.cabin_pressure_kpa = (t / 40) % 2 == 0 ? 78.0 : 78.13;
  return in;
}

}  // namespace

TEST(SafetySupervisor, AnOutOfRangeCabinReadingCannotLatchADepressurizationAndVents) {
  SafetySupervisor s{SafetyConfig{}};
  s.update(cruise(0), kInflate);
  // The sensor's line breaks: 3 kPa absolute is no cabin, it is below the MPXHZ6130A's 15 kPa.
  SafetyInputs in = cruise(40);
  in.cabin_pressure_kpa = 3.0;
  const auto& d = s.update(in, kInflate);
  EXPECT_FALSE(d.faults & kFaultDepressurization);
  EXPECT_TRUE(d.faults & kFaultCabinSensorRange);
  EXPECT_EQ(d.state, SafetyState::kFaultSafe);  // the gauges (channel - cabin) are spoilt too
  EXPECT_EQ(d.command, kVentAll);
  EXPECT_TRUE(logged(d, "cabin sensor reads 3.00 kPa, outside 15..130 kPa: not used"));
  // Above the range is as bad.
  in = cruise(80);
  in.cabin_pressure_kpa = 140.0;
  EXPECT_FALSE(s.update(in, kInflate).faults & kFaultDepressurization);
  // Latched: a reset while it is still out of range is refused, accepted once it reads again.
  in = cruise(120);
  in.cabin_pressure_kpa = 3.0;
  in.reset_requested = true;
  const auto& refused = s.update(in, kInflate);
  EXPECT_EQ(refused.state, SafetyState::kFaultSafe);
  EXPECT_TRUE(logged(refused, "reset refused: cabin sensor 3.00 kPa still outside its range"));
  in = cruise(160);
  in.reset_requested = true;
  EXPECT_EQ(s.update(in, kInflate).state, SafetyState::kNormal);
}

TEST(SafetySupervisor, AnOutOfRangeCabinReadingCannotUnmaskALatchedDepressurization) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.cabin_pressure_kpa = 50.0;
  EXPECT_EQ(s.update(in, kInflate).state, SafetyState::kDepressurized);
  // The sensor fails high (beyond 130 kPa): far above repressurized_kpa, but not a pressure.
  in = cruise(40);
  in.cabin_pressure_kpa = 131.0;
  in.reset_requested = true;
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kDepressurized);
  EXPECT_TRUE(d.faults & kFaultDepressurization);
  EXPECT_TRUE(d.faults & kFaultCabinSensorRange);
  EXPECT_EQ(d.command, kVentAll);
}

TEST(SafetySupervisor, AStuckCabinReadingCannotLatchOrUnmaskADepressurization) {
  SafetyConfig config;
  config.cabin_stuck_after_ms = 10'000;
  SafetySupervisor s{config};
  // A live sensor's one-step wobble is never stuck.
  EXPECT_EQ(run(s, 0, 20'000, kClosed, live_cruise).faults, 0u);
  // From 20 s on the reading is the same to the bit: after 10 s it is stuck, and vents.
  const auto& d = run(s, 20'040, 30'040, kInflate, cruise);
  EXPECT_TRUE(d.faults & kFaultCabinSensorStuck);
  EXPECT_EQ(d.state, SafetyState::kFaultSafe);
  EXPECT_EQ(d.command, kVentAll);
  EXPECT_TRUE(s.last().faults & kFaultCabinSensorStuck);
  // A reset while it is still stuck is refused.
  SafetyInputs in = cruise(30'080);
  in.reset_requested = true;
  EXPECT_TRUE(logged(s.update(in, kInflate), "reset refused: cabin sensor still stuck at 78.000"));
  // It now reads below 55.2 kPa: a sensor the seat no longer trusts latches nothing.
  in = cruise(30'120);
  in.cabin_pressure_kpa = 50.0;
  EXPECT_FALSE(s.update(in, kInflate).faults & kFaultDepressurization);

  // The other way: a latched depressurization, then the sensor sticks at a normal cabin value.
  SafetySupervisor t{config};
  in = cruise(0);
  in.cabin_pressure_kpa = 50.0;
  EXPECT_EQ(t.update(in, kInflate).state, SafetyState::kDepressurized);
  run(t, 40, 10'080, kInflate, cruise);  // 78.0 to the bit for 10 s
  in = cruise(10'120);
  in.reset_requested = true;
  const auto& held = t.update(in, kInflate);
  EXPECT_TRUE(held.faults & kFaultCabinSensorStuck);
  EXPECT_EQ(held.state, SafetyState::kDepressurized);
  EXPECT_TRUE(
      logged(held, "reset refused: cabin 78.0 kPa is no trusted reading at or above 60.0 kPa"));
}

TEST(SafetySupervisor, AStuckCabinSensorClearsOnResetOnceItMovesAgain) {
  SafetyConfig config;
  config.cabin_stuck_after_ms = 10'000;
  SafetySupervisor s{config};
  run(s, 0, 10'040, kClosed, cruise);
  ASSERT_TRUE(s.last().faults & kFaultCabinSensorStuck);
  SafetyInputs in = live_cruise(10'120);  // 78.13: it moved
  in.reset_requested = true;
  const auto& d = s.update(in, kInflate);
  EXPECT_FALSE(d.faults & kFaultCabinSensorStuck);
  EXPECT_EQ(d.state, SafetyState::kNormal);
  EXPECT_TRUE(logged(d, "reset: cabin sensor moved from 78.000 to 78.130 kPa"));
}

TEST(SafetySupervisor, TheHubsDepressurizationVentsAtOnceEvenWithStalePneumatics) {
  SafetySupervisor s{SafetyConfig{}};
  s.update(cruise(0), kInflate);
  // The pneumatic readings stop at t = 0 (the board samples no more); at 400 ms they are stale:
  // the seat holds everything closed...
  SafetyInputs in = cruise(400);
  in.pneumatic_ms = 0;
  EXPECT_EQ(s.update(in, kInflate).command, kClosed);
  // ...then the hub reports the cabin depressurized: vent without waiting for fresh readings,
  // compressor off, and the stale data still reported.
  in.now_ms = 440;
  in.mat_frame_ms = 440;
  in.hub_depressurized = true;
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kDepressurized);
  EXPECT_EQ(d.command, kVentAll);
  EXPECT_TRUE(d.faults & kFaultDepressurization);
  EXPECT_TRUE(d.faults & kFaultStalePneumatics);
  EXPECT_TRUE(logged(d, "the hub reports the cabin depressurized"));
  // A reset is refused while the hub still says so, even with a good reading of the seat's own.
  in = cruise(480);
  in.hub_depressurized = true;
  in.reset_requested = true;
  const auto& refused = s.update(in, kInflate);
  EXPECT_EQ(refused.state, SafetyState::kDepressurized);
  EXPECT_TRUE(logged(refused, "reset refused: the hub still reports the cabin depressurized"));
}

TEST(SafetySupervisor, ALatchedDepressurizationKeepsVentingWhenThePneumaticsGoStale) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.cabin_pressure_kpa = 50.0;
  EXPECT_EQ(s.update(in, kInflate).state, SafetyState::kDepressurized);
  in = cruise(400);
  in.pneumatic_ms = 0;  // no reading since the one that latched it
  const auto& d = s.update(in, kInflate);
  EXPECT_EQ(d.state, SafetyState::kDepressurized);  // above stale_data: not "valves closed"
  EXPECT_EQ(d.command, kVentAll);
  EXPECT_TRUE(d.faults & kFaultStalePneumatics);
}

TEST(SafetySupervisor, MatAndCalibrationFaultsAreReportedWithoutChangingTheState) {
  SafetySupervisor s{SafetyConfig{}};
  SafetyInputs in = cruise(0);
  in.mat_sensor_fault = true;
  in.calibration_fault = true;
  const auto& d = s.update(in, kInflate);
  EXPECT_TRUE(d.faults & kFaultMatSensor);
  EXPECT_TRUE(d.faults & kFaultCalibration);
  EXPECT_EQ(d.state, SafetyState::kNormal);  // sensing copes: cells excluded, factory curves
  EXPECT_EQ(d.command, kInflate);
  const auto& cleared = s.update(cruise(40), kInflate);
  EXPECT_EQ(cleared.faults, 0u);
  EXPECT_TRUE(logged(cleared, "calibration in order"));
}
