// ALAS in closed loop with the simulated seat (physics -> sensing -> controller -> safety), in
// simulated time. Comfort is judged on the simulator's true map.
#include "lab/closed_loop.hpp"

#include <gtest/gtest.h>

using seat_agent::ControlMode;

namespace {

struct Outcome {
  double brd_before = 0;
  double brd_after = 0;
  std::uint32_t faults_seen = 0;
  double max_gauge_kpa = 0;
};

Outcome run(const std::string& passenger, ControlMode mode, double control_s = 40.0) {
  lab::ClosedLoopSeat seat({.passenger = passenger, .recline_deg = 100.0}, 1);
  Outcome out;
  seat.run_s(3.0);
  out.brd_before = seat.model().truth().metrics.brd_percent;
  seat.controller().set_mode(mode);
  double sum = 0;
  int n = 0;
  seat.run_s(control_s, [&](const lab::LoopSample& s) {
    out.faults_seen |= s.safety_faults;
    for (const auto& a : s.truth->air_springs)
      out.max_gauge_kpa = std::max(out.max_gauge_kpa, a.gauge_kpa);
    if (s.t_s > 3.0 + control_s - 1.0) {
      sum += s.truth->metrics.brd_percent;
      ++n;
    }
  });
  out.brd_after = sum / n;
  return out;
}

}  // namespace

TEST(ClosedLoop, AlasLowersTheTrueBrdOfA50thPercentileMaleByAFifthAndBeatsTheThesisLoop) {
  const Outcome alas = run("m50", ControlMode::kAuto);
  const Outcome thesis = run("m50", ControlMode::kThesisP);
  EXPECT_LT(alas.brd_after, 0.8 * alas.brd_before) << alas.brd_before << " -> " << alas.brd_after;
  EXPECT_LT(alas.brd_after, thesis.brd_after);
  // Never near the 6 kPa vent limit, and no safety fault on a healthy seat.
  EXPECT_LT(alas.max_gauge_kpa, 5.9);
  EXPECT_EQ(alas.faults_seen & safety::kLatchedFaults, 0u) << safety::fault_names(alas.faults_seen);
}

TEST(ClosedLoop, AlasComesBackFromPastTheOptimumForA5thPercentileFemale) {
  // The simulator's f05 has a BRD% optimum near 2 kPa, rising past it (docs/simulator.md).
  lab::ClosedLoopSeat seat({.passenger = "f05", .recline_deg = 100.0}, 1);
  seat.run_s(3.0);
  seat.controller().set_mode(ControlMode::kAuto);
  double highest = 0;
  seat.run_s(40.0, [&](const lab::LoopSample& s) {
    highest = std::max(
        highest, 0.5 * (s.truth->air_springs[0].gauge_kpa + s.truth->air_springs[1].gauge_kpa));
  });
  const auto& truth = seat.model().truth();
  const double final_level =
      0.5 * (truth.air_springs[0].gauge_kpa + truth.air_springs[1].gauge_kpa);
  EXPECT_EQ(seat.controller().status().phase, seat_agent::OuterPhase::kHolding);
  EXPECT_LT(final_level, highest - 0.5)
      << "went up to " << highest << ", stayed at " << final_level;
}

// m50 at 110 deg upright: the spine's peak is 19.6 kPa before the seat does anything, and the
// lumbar push raises it (the thesis loop takes it to 20.6 kPa). ALAS's peak guard keeps every cell
// under the thesis's 20 kPa for every seed (the mats' sensor spread differs by seed).
TEST(ClosedLoop, AlasDoesNotPushACellOverTwentyKpaWhereThePeakIsJustUnderIt) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    double alas_max = 0;
    double thesis_max = 0;
    for (const ControlMode mode : {ControlMode::kAuto, ControlMode::kThesisP}) {
      lab::ClosedLoopSeat seat({.passenger = "m50", .recline_deg = 110.0}, seed);
      seat.run_s(3.0);
      ASSERT_LT(seat.model().truth().metrics.peak_kpa, 20.0) << "seed " << seed;
      seat.controller().set_mode(mode);
      double& highest = mode == ControlMode::kAuto ? alas_max : thesis_max;
      seat.run_s(40.0, [&](const lab::LoopSample& s) {
        highest = std::max(highest, s.truth->metrics.peak_kpa);
      });
    }
    EXPECT_LE(alas_max, 20.0) << "seed " << seed;
    EXPECT_GT(thesis_max, 20.0) << "seed " << seed << ": the case must be a real hazard";
  }
}
