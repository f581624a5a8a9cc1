// ALAS against small plants written here: a first-order air-spring (fill rate proportional to
// volts, vent with a time constant) and a comfort cost with a known optimum. Time is simulated.
#include "control/lumbar_controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

using namespace seat_agent;

namespace {

constexpr double kDtMs = 40.0;  // 25 Hz

// dp/dt = 0.12 kPa/s per volt while filling (1.8 kPa/s at 15 V), -p / 0.8 s while venting.
struct AirSpringPlant {
  std::array<double, 2> gauge_kpa{};
  double fill_per_volt = 0.12;  // kPa/s per volt (the seat's pump: ~0.02, 0.3 kPa/s at 15 V)
  void step(const safety::ActuatorCommand& c, double dt_s) {
    for (std::size_t i = 0; i < 2; ++i) {
      if ((c.valves & safety::kInlet) && (c.valves & safety::kFill[i])) {
        gauge_kpa[i] += fill_per_volt * c.compressor_volts * dt_s;
      }
      if (c.valves & safety::kVent[i]) gauge_kpa[i] -= gauge_kpa[i] * dt_s / 0.8;
    }
  }
  PneumaticReading reading(double t_ms) const { return {t_ms, 101.325, gauge_kpa}; }
  double mean_kpa() const { return 0.5 * (gauge_kpa[0] + gauge_kpa[1]); }
  double max_kpa() const { return std::max(gauge_kpa[0], gauge_kpa[1]); }
};

// A seated passenger whose BRD% is lowest when the mean air-spring pressure is optimum_kpa.
Metrics comfort(double mean_gauge_kpa, double optimum_kpa, double t_ms, double load_n = 180.0) {
  Metrics m;
  m.t_ms = t_ms;
  m.has_contact = true;
  m.total_force_n = load_n;
  m.brd_percent = 14.0 + 2.0 * std::pow(mean_gauge_kpa - optimum_kpa, 2.0);
  m.peak_kpa = 12.0;
  m.cop_y_m = 0.22;
  m.region_share = {0.08, 0.02, 0.02, 0.4, 0.48};
  return m;
}

struct Loop {
  LumbarController alas{ControllerConfig{}};
  AirSpringPlant plant;
  double t_ms = 0;
  int volts_changes = 0;
  std::uint8_t last_volts = 0;
  // The measured peak: base + per_kpa x the mean air-spring pressure; the largest seen.
  double peak_base_kpa = 12.0;
  double peak_per_kpa = 0.0;
  double peak_seen_kpa = 0.0;
  bool flat_cost = false;
  // Optional: the region-box part of the cost falls with pressure while BRD% rises (the box
  // pulls one way, BRD% the other); or BRD% has a narrow notch (a cliff edge) at notch_kpa.
  bool box_against_brd = false;
  double notch_kpa = -1;
  // Optional: a flat BRD% of 16 with a broad valley this deep at 2 kPa (2 kPa wide either side).
  double valley_depth = -1;
  double cop_y_m = 0.22;  // where the load sits along the spine
  // Called each frame with the phase, the mean pressure and the request (optional).
  std::function<void(OuterPhase, double, const safety::ActuatorCommand&)> watch;

  // ALAS in auto from empty for `seconds` (optimum at 2.5 kPa); its search must end holding.
  void search(double seconds) {
    alas.set_mode(ControlMode::kAuto);
    run(seconds, 2.5);
    EXPECT_EQ(alas.status().phase, OuterPhase::kHolding);
  }

  // Runs for `seconds` with the comfort optimum at optimum_kpa; returns the last command.
  safety::ActuatorCommand run(double seconds, double optimum_kpa, double load_n = 180.0) {
    safety::ActuatorCommand c;
    for (int k = 0; k < static_cast<int>(seconds * 1000 / kDtMs); ++k) {
      t_ms += kDtMs;
      const double mean = plant.mean_kpa();
      Metrics m = comfort(mean, optimum_kpa, t_ms, load_n);
      m.peak_kpa = peak_base_kpa + peak_per_kpa * mean;
      if (flat_cost) m.brd_percent = 14.0;
      if (box_against_brd) {
        m.brd_percent = 14.0 + 2.0 * mean;                   // worse with every kPa
        m.zenk.distance = std::max(0.0, 0.5 - 0.15 * mean);  // the box nearer with every kPa
      }
      if (notch_kpa >= 0) {
        // Broad valley at 2 kPa (BRD% 16), and a deeper notch 0.2 kPa wide at notch_kpa.
        m.brd_percent =
            16.0 + 2.0 * std::pow(mean - 2.0, 2.0) - (std::abs(mean - notch_kpa) < 0.1 ? 6.0 : 0.0);
      }
      if (valley_depth >= 0) {
        m.brd_percent = 16.0 - valley_depth * std::max(0.0, 1.0 - std::abs(mean - 2.0) / 2.0);
      }
      m.cop_y_m = cop_y_m;
      peak_seen_kpa = std::max(peak_seen_kpa, m.peak_kpa);
      c = alas.update(t_ms, &m, plant.reading(t_ms));
      if (watch) watch(alas.status().phase, mean, c);
      EXPECT_LE(c.compressor_volts, 15);
      volts_changes += c.compressor_volts != last_volts;
      last_volts = c.compressor_volts;
      plant.step(c, kDtMs / 1000.0);
    }
    return c;
  }
};

}  // namespace

// BRD% + box_weight x box distance + peak_weight x kPa over peak_soft_kpa:
// 20 + 40 x 0.1 + 1 x (18 - 16) = 26; a peak under the soft limit adds nothing.
TEST(ComfortCost, WeighsTheBoxAndThePeakAsConfigured) {
  const ControllerConfig config;
  EXPECT_DOUBLE_EQ(comfort_cost(config, 20.0, 0.1, 18.0), 26.0);
  EXPECT_DOUBLE_EQ(comfort_cost(config, 20.0, 0.1, 12.0), 24.0);
  ControllerConfig heavier = config;
  heavier.box_weight = 80.0;
  EXPECT_DOUBLE_EQ(comfort_cost(heavier, 20.0, 0.1, 12.0), 28.0);
}

TEST(LumbarController, OffModeRequestsNothing) {
  LumbarController alas{ControllerConfig{}};
  const Metrics m = comfort(0, 2, 0);
  EXPECT_EQ(alas.update(0, &m, {}), (safety::ActuatorCommand{}));
}

TEST(LumbarController, ManualLevelIsTrackedWithoutSustainedOscillation) {
  Loop loop;
  loop.alas.set_mode(ControlMode::kManual);
  loop.alas.set_manual_level(5);  // 5 / 10 of 5.5 kPa = 2.75 kPa
  loop.run(8.0, 0);
  EXPECT_NEAR(loop.plant.gauge_kpa[0], 2.75, 0.15);
  EXPECT_NEAR(loop.plant.gauge_kpa[1], 2.75, 0.15);
  // Holding: over the next 10 s the valves stay shut and the compressor off.
  const int changes_before = loop.volts_changes;
  const auto c = loop.run(10.0, 0);
  EXPECT_EQ(c.compressor_volts, 0);
  EXPECT_EQ(loop.volts_changes, changes_before);
}

TEST(LumbarController, SetPointChangesAreRateLimitedForThePassenger) {
  Loop loop;
  loop.alas.set_mode(ControlMode::kManual);
  loop.alas.set_manual_level(10);  // 5.5 kPa
  loop.run(1.0, 0);
  // 1.2 kPa/s: after 1 s the set-point is at most 1.2 kPa however fast the pump could go.
  EXPECT_LE(loop.alas.status().setpoint_kpa[0], 1.2 + 1e-9);
  EXPECT_LE(loop.plant.gauge_kpa[0], 1.2 + 0.15);
}

TEST(LumbarController, VentsWhenTheSetPointDrops) {
  Loop loop;
  loop.plant.gauge_kpa = {3.0, 3.0};
  loop.alas.set_mode(ControlMode::kManual);
  loop.alas.set_manual_level(2);  // 1.1 kPa
  loop.run(6.0, 0);
  EXPECT_NEAR(loop.plant.gauge_kpa[0], 1.1, 0.15);
}

TEST(LumbarController, IntegratorStaysBoundedWhenThePumpCannotKeepUp) {
  LumbarController alas{ControllerConfig{}};
  alas.set_mode(ControlMode::kManual);
  alas.set_manual_level(10);
  PneumaticReading stuck{0, 101.325, {0.0, 0.0}};  // a blocked hose: nothing ever rises
  for (int k = 1; k <= 1000; ++k) {
    stuck.t_ms = k * kDtMs;
    const auto c = alas.update(stuck.t_ms, nullptr, stuck);
    EXPECT_LE(c.compressor_volts, 15);
  }
  EXPECT_LE(std::abs(alas.status().integrator_volts), ControllerConfig{}.integrator_limit_volts);
}

TEST(LumbarController, CompressorVoltsRiseNoFasterThanTheSlewLimit) {
  LumbarController alas{ControllerConfig{}};
  alas.set_mode(ControlMode::kManual);
  alas.set_manual_level(10);
  PneumaticReading p{0, 101.325, {0.0, 0.0}};
  int previous = 0;
  for (int k = 1; k <= 100; ++k) {
    p.t_ms = k * kDtMs;
    const int volts = alas.update(p.t_ms, nullptr, p).compressor_volts;
    // 30 V/s at 25 Hz: at most 1.2 V per frame above the 5 V minimum run (+1 for rounding).
    if (previous > 0) {
      EXPECT_LE(volts - previous, 2);
    }
    previous = volts;
  }
}

TEST(LumbarController, AutoFindsTheComfortOptimumComesBackToItAndHolds) {
  Loop loop;
  loop.search(20.0);
  const double mean = loop.plant.mean_kpa();
  EXPECT_NEAR(mean, 2.5, 0.3);  // within a search step of the optimum
  EXPECT_GT(loop.alas.status().best_cost, 0.0);
}

// The seat's pump (0.3 kPa/s at 15 V) is slower than the set-point's 1.2 kPa/s, so the set-point
// runs ahead of the pressure. When the sweep turns back, no more air goes in: the pressure at the
// decision is the highest of the search (within a frame's fill), not what the set-point walking
// back at 1.2 kPa/s would have let in over seconds. And the fills run at full volts.
TEST(LumbarController, TheSweepPutsInNoAirPastTheMomentItTurnsBack) {
  Loop loop;
  loop.plant.fill_per_volt = 0.02;
  bool turned = false;
  double at_turn_kpa = 0;
  double highest_after_kpa = 0;
  int fill_frames = 0;
  int full_volts_frames = 0;
  loop.watch = [&](OuterPhase phase, double mean, const safety::ActuatorCommand& c) {
    if (!turned && phase != OuterPhase::kSearching) {
      turned = true;
      at_turn_kpa = mean;
    }
    if (turned) highest_after_kpa = std::max(highest_after_kpa, mean);
    if (!turned && c.compressor_volts > 0) {
      ++fill_frames;
      full_volts_frames += c.compressor_volts == 15;
    }
  };
  loop.alas.set_mode(ControlMode::kAuto);
  loop.run(60.0, 1.5);
  ASSERT_TRUE(turned);
  EXPECT_GT(at_turn_kpa, 1.5);                        // it went past the optimum to see it...
  EXPECT_LT(highest_after_kpa, at_turn_kpa + 0.02);   // ...and filled no further once it knew
  EXPECT_GT(full_volts_frames, fill_frames * 3 / 4);  // past the slew from the 5 V start
  EXPECT_EQ(loop.alas.status().phase, OuterPhase::kHolding);
  EXPECT_NEAR(loop.plant.mean_kpa(), 1.5, 0.3);
}

// The sweep splits the push evenly whoever sits there: with the optimum at the range's top, a
// short passenger (the load low on the mat) gets both air-springs near 5.5 kPa, not the lower one
// at the top and the upper one far below it.
TEST(LumbarController, TheSweepHeadsForTheRangesTopCorner) {
  Loop loop;
  loop.cop_y_m = 0.12;
  loop.alas.set_mode(ControlMode::kAuto);
  loop.run(30.0, 8.0);  // the cost falls all the way up
  EXPECT_EQ(loop.alas.status().phase, OuterPhase::kHolding);
  EXPECT_DOUBLE_EQ(loop.alas.status().lower_share, 0.5);
  EXPECT_GT(loop.plant.gauge_kpa[0], 5.1);
  EXPECT_GT(loop.plant.gauge_kpa[1], 5.1);
}

// The thesis keeps cells under 20 kPa: a sweep that raises the measured peak to the guard
// (19 kPa) stops there and comes back below it, though the cost would have gone on falling.
TEST(LumbarController, AutoStopsTheSweepWhenTheMeasuredPeakReachesTheGuard) {
  Loop loop;
  loop.peak_base_kpa = 17.0;
  loop.peak_per_kpa = 1.0;  // 19 kPa at a mean of 2 kPa
  loop.alas.set_mode(ControlMode::kAuto);
  loop.run(30.0, 4.5);
  EXPECT_EQ(loop.alas.status().phase, OuterPhase::kHolding);
  const double mean = loop.plant.mean_kpa();
  EXPECT_LT(mean, 2.0 + 0.15);  // below the guard, within the inner loop's deadband
  EXPECT_GT(mean, 1.0);         // still the best the guard allowed, not empty
  EXPECT_LT(loop.peak_seen_kpa, 19.6);
}

TEST(LumbarController, AutoDoesNotInflateWhenThePeakIsAlreadyAtTheGuard) {
  Loop loop;
  loop.peak_base_kpa = 19.5;
  loop.search(20.0);
  EXPECT_LT(loop.plant.max_kpa(), 0.3);
}

// A peak the passenger had before the seat did anything (far over 20 kPa, elsewhere on the
// back) is not the actuation's: the search goes on.
TEST(LumbarController, APeakAlreadyFarOverTheLimitDoesNotStopTheSearch) {
  Loop loop;
  loop.peak_base_kpa = 25.0;
  loop.search(20.0);
  EXPECT_NEAR(loop.plant.mean_kpa(), 2.5, 0.3);
}

// Nothing along the sweep is clearly better than where it started: go back there.
TEST(LumbarController, ABestNoClearerThanTheStartGoesBackToTheStart) {
  Loop loop;
  loop.flat_cost = true;
  loop.search(30.0);
  EXPECT_LT(loop.plant.max_kpa(), 0.3);
}

// Going back to a best's pressures may not hold what the sweep saw there (a slack membrane holds
// a different amount of air at the same pressure), so a gain of a couple of BRD% points is not
// worth the actuation: it must beat the start by min_gain_cost (2.5); a clear one is taken.
TEST(LumbarController, AGainBelowMinGainCostIsNotWorthTheActuation) {
  Loop shallow;
  shallow.valley_depth = 2.0;
  shallow.search(30.0);
  EXPECT_LT(shallow.plant.max_kpa(), 0.3);

  // With a threshold of 1 the same shallow valley is taken: the threshold is what decides.
  Loop eager;
  eager.valley_depth = 2.0;
  ControllerConfig eager_config;
  eager_config.min_gain_cost = 1.0;
  eager.alas = LumbarController{eager_config};
  eager.alas.set_mode(ControlMode::kAuto);
  eager.run(30.0, 2.5);
  EXPECT_GT(eager.plant.max_kpa(), 1.0);

  Loop clear;
  clear.valley_depth = 5.0;
  clear.search(30.0);
  EXPECT_NEAR(clear.plant.mean_kpa(), 2.0, 0.6);
}

// The box is sought while lowering BRD%, not at its expense: a cost that the box term lowers as
// BRD% rises leaves the air-springs where they were.
TEST(LumbarController, APointWhereBrdIsWorseThanAtTheStartIsNeverTheBest) {
  Loop loop;
  loop.box_against_brd = true;
  loop.search(30.0);
  EXPECT_LT(loop.plant.max_kpa(), 0.3);
}

// A best at the edge of a cliff cannot be held to within a pressure count: the search takes the
// point whose neighbourhood is good, the broad valley, over a notch 0.2 kPa wide.
TEST(LumbarController, TheBestIsJudgedByItsNeighbourhoodNotOneLowPoint) {
  Loop loop;
  loop.notch_kpa = 3.2;
  loop.search(30.0);
  EXPECT_NEAR(loop.plant.mean_kpa(), 2.0, 0.3);
  // With the neighbourhood off, the same search goes for the notch.
  ControllerConfig config;
  config.robust_span_kpa = 0;
  Loop notch;
  notch.alas = LumbarController(config);
  notch.notch_kpa = 3.2;
  notch.alas.set_mode(ControlMode::kAuto);
  notch.run(30.0, 2.5);
  EXPECT_NEAR(notch.plant.mean_kpa(), 3.2, 0.3);
}

// The thesis link: the board fills or vents both air-springs together. Coupled, ALAS never asks
// to fill one while venting the other (the board would vent both), and still finds the optimum.
TEST(LumbarController, CoupledAirSpringsSearchOnePressureAndMoveBothTogether) {
  ControllerConfig config;
  config.coupled_air_springs = true;
  Loop loop;
  loop.alas = LumbarController(config);
  loop.alas.set_mode(ControlMode::kAuto);
  // An off-centre load would split the push between the air-springs if they were independent.
  int mixed = 0;
  int commands = 0;
  for (int k = 0; k < static_cast<int>(25'000 / kDtMs); ++k) {
    loop.t_ms += kDtMs;
    const double mean = loop.plant.mean_kpa();
    Metrics m = comfort(mean, 2.0, loop.t_ms);
    m.cop_y_m = 0.12;  // low on the mat: a short passenger
    m.region_share[0] = 0.02;
    const safety::ActuatorCommand c =
        loop.alas.update(loop.t_ms, &m, loop.plant.reading(loop.t_ms));
    const bool fills = (c.valves & (safety::kFill[0] | safety::kFill[1])) != 0;
    const bool vents = (c.valves & safety::kVentBoth) != 0;
    mixed += fills && vents;
    if (fills) {
      EXPECT_EQ(c.valves & (safety::kFill[0] | safety::kFill[1]),
                safety::kFill[0] | safety::kFill[1]);
    }
    if (vents) {
      EXPECT_EQ(c.valves & safety::kVentBoth, safety::kVentBoth);
    }
    commands += fills || vents;
    loop.plant.step(c, kDtMs / 1000.0);
  }
  EXPECT_EQ(mixed, 0);
  EXPECT_GT(commands, 0);
  EXPECT_DOUBLE_EQ(loop.alas.status().lower_share, 0.5);
  EXPECT_DOUBLE_EQ(loop.alas.status().setpoint_kpa[0], loop.alas.status().setpoint_kpa[1]);
  EXPECT_EQ(loop.alas.status().phase, OuterPhase::kHolding);
  EXPECT_NEAR(loop.plant.mean_kpa(), 2.0, 0.35);
}

TEST(LumbarController, AutoRestartsTheSearchWhenThePassengerChanges) {
  Loop loop;
  loop.alas.set_mode(ControlMode::kAuto);
  loop.run(20.0, 2.5);
  ASSERT_EQ(loop.alas.status().searches, 1);
  // A recline puts more load on the backrest and moves the optimum to 1.0 kPa.
  loop.run(25.0, 1.0, 220.0);
  EXPECT_EQ(loop.alas.status().searches, 2);
  const double mean = loop.plant.mean_kpa();
  EXPECT_NEAR(mean, 1.0, 0.35);
}

// BRD% alone jumps when an element crosses the active threshold while the held air-springs wander
// within their deadband; with the load and where it sits unchanged that is no reason to search
// again (the passenger would feel the air-springs empty and refill).
TEST(LumbarController, AutoHoldsThroughABrdJumpWhileTheLoadStaysPut) {
  Loop loop;
  loop.alas.set_mode(ControlMode::kAuto);
  loop.run(20.0, 2.5);
  ASSERT_EQ(loop.alas.status().phase, OuterPhase::kHolding);
  loop.run(10.0, 1.0);  // BRD% up by 4.5 points, same load, same shares
  EXPECT_EQ(loop.alas.status().searches, 1);
  EXPECT_EQ(loop.alas.status().phase, OuterPhase::kHolding);
}

TEST(LumbarController, AutoEmptiesTheAirSpringsWhenTheSeatIsEmpty) {
  LumbarController alas{ControllerConfig{}};
  alas.set_mode(ControlMode::kAuto);
  Metrics empty;
  const auto c = alas.update(0, &empty, {0, 101.325, {2.0, 2.0}});
  EXPECT_EQ(alas.status().phase, OuterPhase::kIdle);
  alas.update(40, &empty, {40, 101.325, {2.0, 2.0}});
  EXPECT_TRUE(alas.update(80, &empty, {80, 101.325, {2.0, 2.0}}).valves & safety::kVent[0]);
  (void)c;
}

TEST(LumbarController, ThesisModeIsProportionalWithTheThesisGainAndRounding) {
  LumbarController alas{ControllerConfig{}};
  alas.set_mode(ControlMode::kThesisP);
  Metrics m = comfort(0, 2, 0);
  m.region_share[4] = 0.20;  // lumbar share below the box's nearest point
  m.zenk.nearest_share[4] = 0.28;
  // Set-point = 0 + 30 x 0.08 = 2.4 kPa; volts = round(15/6 x 2.4) = 6.
  const auto c = alas.update(0, &m, {0, 101.325, {0.0, 0.0}});
  EXPECT_EQ(c.compressor_volts, 6);
  EXPECT_EQ(c.valves, safety::kInlet | safety::kFill[0] | safety::kFill[1]);
}

TEST(LumbarController, WarmStartGoesStraightToTheLearnedSettings) {
  Loop loop;
  loop.alas.set_preference({.learned_gauge_kpa = std::array<double, 2>{3.0, 3.0}});
  loop.alas.set_mode(ControlMode::kAuto);
  loop.run(10.0, 3.0);
  EXPECT_EQ(loop.alas.status().phase, OuterPhase::kHolding);
  EXPECT_NEAR(loop.plant.gauge_kpa[0] + loop.plant.gauge_kpa[1], 6.0, 0.3);
}

TEST(ControllerConfig, RejectsASetPointLimitAtOrAboveTheSafetyVentLimit) {
  ControllerConfig config;
  config.max_setpoint_kpa = 6.0;
  EXPECT_EQ(config.validate().size(), 1u);
  EXPECT_THROW(LumbarController{config}, std::invalid_argument);
}
