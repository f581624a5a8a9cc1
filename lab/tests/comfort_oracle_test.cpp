// The comfort oracle: its search on plants whose best pressures are known, its minimum fill time
// against the closed form of the simulator's pump and valve equations, and the oracle on the
// simulated seat against what ALAS holds there.
#include "lab/comfort_oracle.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <stdexcept>

#include "lab/closed_loop.hpp"
#include "lab/seat_oracle.hpp"
#include "sim/pneumatics.hpp"

namespace {

using Kpa = std::array<double, 2>;
const seat_agent::ControllerConfig kCost{};

// A bowl of BRD% with its bottom at `best`, nothing else moving: the cost is its BRD%.
lab::SteadyStateFn bowl(Kpa best, double bottom_brd = 10.0) {
  return [=](const Kpa& p) {
    const double d0 = p[0] - best[0];
    const double d1 = p[1] - best[1];
    return lab::ComfortPoint{.brd_percent = bottom_brd + 4.0 * (d0 * d0 + d1 * d1),
                             .box_distance = 0.0,
                             .peak_kpa = 12.0};
  };
}

lab::OracleLimits from_empty(const lab::SteadyStateFn& plant) {
  return {.start_kpa = {0.0, 0.0}, .start = plant({0.0, 0.0})};
}

TEST(ComfortOracle, FindsAPlantedOptimumThatIsNotOnTheCoarseGrid) {
  const auto plant = bowl({2.35, 3.70});  // the coarse grid steps 0.25: neither is on it
  const lab::OracleOptimum best =
      lab::search_oracle(plant, lab::OracleGrid{}, from_empty(plant), kCost, false);
  EXPECT_NEAR(best.gauge_kpa[0], 2.35, 1e-9);
  EXPECT_NEAR(best.gauge_kpa[1], 3.70, 1e-9);
  EXPECT_NEAR(best.comfort.brd_percent, 10.0, 1e-9);
  EXPECT_NEAR(best.cost, 10.0, 1e-9);
  // 23 x 23 coarse points, and fine windows far smaller than the exhaustive 111 x 111.
  EXPECT_GE(best.points_evaluated, 23 * 23);
  EXPECT_LT(best.points_evaluated, 111 * 111 / 4);
}

TEST(ComfortOracle, TheExhaustiveGridFindsANarrowWellTheCoarsePassStepsOver) {
  // A broad bowl at (4, 4) and, between coarse points, a well 0.1 kPa wide that is better.
  const auto broad = bowl({4.0, 4.0}, 12.0);
  const lab::SteadyStateFn plant = [&](const Kpa& p) {
    lab::ComfortPoint c = broad(p);
    if (std::abs(p[0] - 1.15) < 0.06 && std::abs(p[1] - 2.10) < 0.06) c.brd_percent = 5.0;
    return c;
  };
  lab::OracleGrid grid;
  const auto coarse_fine = lab::search_oracle(plant, grid, from_empty(plant), kCost, false);
  EXPECT_NEAR(coarse_fine.gauge_kpa[0], 4.0, 1e-9);  // what a coarse-then-fine search can miss
  grid.coarse_step_kpa = grid.fine_step_kpa;
  const auto exhaustive = lab::search_oracle(plant, grid, from_empty(plant), kCost, false);
  EXPECT_NEAR(exhaustive.comfort.brd_percent, 5.0, 1e-9);
  EXPECT_NEAR(exhaustive.gauge_kpa[0], 1.10, 1e-9);  // the lowest pressures of the well's
  EXPECT_NEAR(exhaustive.gauge_kpa[1], 2.05, 1e-9);  // 3 x 3 fine points (ties go low)
  EXPECT_EQ(exhaustive.points_evaluated, 111 * 111);
}

TEST(ComfortOracle, CoupledAirSpringsAreSearchedOnTheDiagonalOnly) {
  // The bowl's bottom is off the diagonal; on it, (p - 2)^2 + (p - 4)^2 is least at p = 3.
  const auto plant = bowl({2.0, 4.0});
  const auto best = lab::search_oracle(plant, lab::OracleGrid{}, from_empty(plant), kCost, true);
  EXPECT_NEAR(best.gauge_kpa[0], 3.0, 1e-9);
  EXPECT_NEAR(best.gauge_kpa[1], 3.0, 1e-9);
  EXPECT_NEAR(best.comfort.brd_percent, 10.0 + 4.0 * 2.0, 1e-9);
  EXPECT_LT(best.points_evaluated, 60);
}

TEST(ComfortOracle, APointThatPushesACellOverTwentyKpaIsNotTheBest) {
  // The peak rises with the pressures: over 20 kPa beyond p1 + p2 = 2.5, where the bowl's bottom
  // (2.35, 3.70) lies. On that line the nearest points to it are p1 = p2 - 1.35 = 0.575.
  const auto brd = bowl({2.35, 3.70});
  const lab::SteadyStateFn plant = [&](const Kpa& p) {
    lab::ComfortPoint c = brd(p);
    c.peak_kpa = 14.999 + 2.0 * (p[0] + p[1]);  // a margin for the grid's rounding
    return c;
  };
  const auto best = lab::search_oracle(plant, lab::OracleGrid{}, from_empty(plant), kCost, false);
  EXPECT_LE(best.comfort.peak_kpa, 20.0 + 1e-9);
  EXPECT_NEAR(best.gauge_kpa[0], 0.575, 0.0251);
  EXPECT_NEAR(best.gauge_kpa[1], 1.925, 0.0251);
  // A passenger whose own peak is over the limit already: not the seat's doing, no constraint
  // (the cost's peak term still weighs it).
  lab::OracleLimits high = from_empty(plant);
  high.start.peak_kpa = 21.0;
  const auto unguarded = lab::search_oracle(plant, lab::OracleGrid{}, high, kCost, false);
  EXPECT_GT(unguarded.comfort.peak_kpa, 20.0);
  EXPECT_GT(unguarded.gauge_kpa[0] + unguarded.gauge_kpa[1], 2.5);
}

TEST(ComfortOracle, ABetterBoxBoughtWithAWorseBrdIsNotTheBest) {
  // Air in the lower air-spring brings the shares toward the box but raises BRD%: the cost falls
  // (40 per unit of box distance against 1 per BRD% point) yet BRD% is worse than the start's.
  const lab::SteadyStateFn plant = [](const Kpa& p) {
    return lab::ComfortPoint{.brd_percent = 19.999 + p[0] - 0.5 * p[1],  // 0.001: for rounding
                             .box_distance = 0.3 - 0.05 * p[0],
                             .peak_kpa = 12.0};
  };
  lab::OracleLimits limits = from_empty(plant);
  limits.start.brd_percent = 20.0;
  const auto best = lab::search_oracle(plant, lab::OracleGrid{}, limits, kCost, false);
  EXPECT_LE(best.comfort.brd_percent, 20.0);
  // Along p1 = 0.5 p2 BRD% stays at the start's and the box term falls: the top of that line.
  EXPECT_NEAR(best.gauge_kpa[1], 5.5, 1e-9);
  EXPECT_NEAR(best.gauge_kpa[0], 2.75, 1e-9);
}

TEST(ComfortOracle, WhereNothingIsFeasibleTheStartIsTheBest) {
  const lab::SteadyStateFn unsolvable = [](const Kpa&) {
    return lab::ComfortPoint{.brd_percent = 1.0, .box_distance = 0, .peak_kpa = 5, .valid = false};
  };
  const lab::OracleLimits limits{
      .start_kpa = {0.2, 0.1}, .start = {.brd_percent = 30.0, .box_distance = 0.1, .peak_kpa = 9}};
  const auto best = lab::search_oracle(unsolvable, lab::OracleGrid{}, limits, kCost, false);
  EXPECT_EQ(best.gauge_kpa, (Kpa{0.2, 0.1}));
  EXPECT_NEAR(best.cost, 30.0 + kCost.box_weight * 0.1, 1e-9);
}

TEST(ComfortOracle, ABadGridIsRefusedNamingTheField) {
  const auto plant = bowl({1.0, 1.0});
  lab::OracleGrid grid;
  grid.coarse_step_kpa = 0.12;  // not a multiple of 0.05
  try {
    (void)lab::search_oracle(plant, grid, from_empty(plant), kCost, false);
    FAIL() << "accepted a coarse step that is not a multiple of the fine one";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("coarse_step_kpa"), std::string::npos) << e.what();
  }
  grid = {};
  grid.max_kpa = 6.5;
  EXPECT_NE(grid.validate().at(0).find("max_kpa"), std::string::npos);
}

// Two rigid 20 L tanks on the simulator's pneumatics (compressor, manifold, valves, leak): the
// air-springs held flat, their dead volume that large. (A real air-spring fills slowly because
// its volume grows, about 1.5 L each; a rigid litre would fill to 4 kPa in a quarter second.)
class RigidAirSprings final : public lab::FillPlant {
 public:
  static constexpr double kCabinKpa = 101.325;
  static constexpr double kVolumeM3 = 20e-3;
  RigidAirSprings() : air_(params(), kCabinKpa) {}
  static sim::PneumaticParams params() {
    sim::PneumaticParams p;
    p.dead_volume_m3 = kVolumeM3;
    return p;
  }
  void step(double dt_s, std::uint8_t valves, std::uint8_t volts) override {
    air_.step(dt_s, valves, volts, kCabinKpa);
  }
  Kpa gauge_kpa() const override {
    return {air_.gauge_kpa(0, kCabinKpa), air_.gauge_kpa(1, kCabinKpa)};
  }
  const sim::Pneumatics& air() const { return air_; }

 private:
  sim::Pneumatics air_;
};

// The closed form, from sim/src/pneumatics.cpp at full volts (drive 1). Gauge pressures in Pa.
//   compressor  Q = Q0 (1 - p_m / p_s),  Q0 = p_c F / (R T)   (F the free flow, p_s the stall)
//   fill valve  q = G (p_m - p),  leak  l = L p
// The manifold's time constant is ~3 ms, so it follows the air-springs: with m of them open at
// one pressure p, Q = m G (p_m - p) gives p_m = (Q0 + m G p) / (m G + a), a = Q0 / p_s, and each
// gets q = G (Q0 - a p) / (m G + a). The gas the manifold keeps as p_m rises with p acts as
// V_m G / (m G + a) of extra volume per air-spring, so with V the air-spring's fixed volume
//   (V + V_m G / (m G + a)) / (R T) dp/dt = A - B p,  A = G Q0 / (m G + a),  B = G a / (m G + a) +
//   L t(p0 -> p1) = tau ln((A - B p0) / (A - B p1)),  tau = (V + V_m G / (m G + a)) / (R T B).
double closed_form_fill_s(const sim::Pneumatics& air, double volume_m3, int open, double from_kpa,
                          double to_kpa) {
  const sim::PneumaticParams& p = air.params();
  const double rt = sim::kGasConstant * p.temperature_k;
  const double q0 = RigidAirSprings::kCabinKpa * 1000.0 * p.compressor_free_flow_m3_per_s / rt;
  const double a = q0 / (p.compressor_stall_kpa * 1000.0);
  const double g = p.fill_conductance;
  const double den = open * g + a;
  const double big_a = g * q0 / den;
  const double big_b = g * a / den + p.leak_conductance;
  const double tau = (volume_m3 + p.manifold_volume_m3 * g / den) / (rt * big_b);
  return tau * std::log((big_a - big_b * from_kpa * 1000.0) / (big_a - big_b * to_kpa * 1000.0));
}

// Left out of the closed form: the manifold's first charge, V_m / (R T m G) = 6 ms for one open
// valve, and its recharge when a valve closes (measured: 5 ms and 12 ms behind the formula).
double tolerance_s(double expected_s) { return 0.015 + 1e-3 * expected_s; }

TEST(MinimumFillTime, MatchesThePumpsClosedFormForOneRigidAirSpring) {
  RigidAirSprings plant;
  const double v = RigidAirSprings::kVolumeM3;
  const double expected = closed_form_fill_s(plant.air(), v, 1, 0.0, 4.0);
  const lab::FillTime t = lab::minimum_fill_time(plant, {0.0, 4.0}, false, {});
  ASSERT_TRUE(t.reached);
  EXPECT_NEAR(t.seconds, expected, tolerance_s(expected));
  EXPECT_GT(expected, 2.0);  // many steps: the interpolation is not what makes it match
  EXPECT_NEAR(plant.gauge_kpa()[0], 0.0, 1e-3);  // the other air-spring was never opened
}

TEST(MinimumFillTime, MatchesTheClosedFormForTwoFillingTogetherThenOneAlone) {
  RigidAirSprings plant;
  const double v = RigidAirSprings::kVolumeM3;
  // Both rise together to 2.5 kPa, where the lower closes; the upper goes on alone to 5 kPa.
  const double expected = closed_form_fill_s(plant.air(), v, 2, 0.0, 2.5) +
                          closed_form_fill_s(plant.air(), v, 1, 2.5, 5.0);
  const lab::FillTime t = lab::minimum_fill_time(plant, {2.5, 5.0}, false, {});
  ASSERT_TRUE(t.reached);
  EXPECT_NEAR(t.seconds, expected, tolerance_s(expected));
  EXPECT_NEAR(plant.gauge_kpa()[0], 2.5, 0.05);
  EXPECT_NEAR(plant.gauge_kpa()[1], 5.0, 0.05);
}

TEST(MinimumFillTime, CoupledValvesFillBothTogether) {
  RigidAirSprings plant;
  const double v = RigidAirSprings::kVolumeM3;
  const double expected = closed_form_fill_s(plant.air(), v, 2, 0.0, 3.0);
  const lab::FillTime t = lab::minimum_fill_time(plant, {3.0, 3.0}, true, {});
  ASSERT_TRUE(t.reached);
  EXPECT_NEAR(t.seconds, expected, tolerance_s(expected));
}

TEST(MinimumFillTime, ATargetPastWhatThePumpCanGiveIsNotReached) {
  RigidAirSprings plant;
  // A / B, where the fill stops, is just under the pump's 40 kPa stall: 45 is never reached.
  const lab::FillTime t = lab::minimum_fill_time(plant, {45.0, 0.0}, false, {.max_s = 60.0});
  EXPECT_FALSE(t.reached);
  EXPECT_EQ(t.seconds, 60.0);
}

// On the simulated seat: what ALAS holds for m50 at 100 deg is a point the oracle could have
// chosen, so the oracle's cost is no higher (up to a fine grid step), and the pump needs longer
// to take the air-springs to the oracle's (higher) pressures than nothing.
TEST(SeatOracle, IsAtLeastAsGoodAsWhatAlasHoldsOnTheSimulatedSeat) {
  lab::ClosedLoopSeat seat({.passenger = "m50", .recline_deg = 100.0}, 1);
  seat.run_s(3.0);
  const lab::SeatOracle o = lab::seat_oracle(seat.model(), {}, kCost, false);
  seat.controller().set_mode(seat_agent::ControlMode::kAuto);
  seat.run_s(40.0);
  const lab::ComfortPoint held = lab::comfort_of(seat.model().truth());
  const double held_cost =
      seat_agent::comfort_cost(kCost, held.brd_percent, held.box_distance, held.peak_kpa);
  EXPECT_LT(held.brd_percent, o.start.brd_percent);
  EXPECT_LE(o.best.cost, held_cost + 0.5) << "ALAS holds a better point than the oracle found";
  EXPECT_LT(o.best.comfort.brd_percent, o.start.brd_percent);
  ASSERT_TRUE(o.fill.reached);
  EXPECT_GT(o.fill.seconds, 5.0);
  EXPECT_LT(o.fill.seconds, 40.0);
}

}  // namespace
