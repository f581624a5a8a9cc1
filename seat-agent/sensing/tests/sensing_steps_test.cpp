// Each step of the raw-frame -> pressure pipeline alone, with the expected numbers worked by hand.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "firmware_bridge/electrical.hpp"
#include "mat/mat_spec.hpp"
#include "sensing/calibration_set.hpp"
#include "sensing/pchip.hpp"
#include "sensing/pressure_pipeline.hpp"

using namespace seat_agent;

namespace {

constexpr std::size_t kN = 72;

// Conductance giving divider voltage v: V = 5 x / (x + 1), x = R_M G => G = v / (5 - v) * 100 uS.
double conductance_for_volts(double v) { return v / (5.0 - v) * 100.0; }

std::vector<float> uniform_frame(double conductance_us) {
  return std::vector<float>(kN, static_cast<float>(conductance_us));
}

SensingConfig no_creep() {
  SensingConfig c;
  c.creep.enabled = false;
  return c;
}

}  // namespace

TEST(Divider, ConductanceAndCountsGiveTheThesisVoltage) {
  // 100 uS: R_M G = 10 kOhm * 1e-4 S = 1, V = 5 * 1 / 2 = 2.5 V.
  EXPECT_NEAR(divider_volts_from_conductance_us(100.0), 2.5, 1e-12);
  EXPECT_DOUBLE_EQ(divider_volts_from_conductance_us(0.0), 0.0);
  EXPECT_DOUBLE_EQ(divider_volts_from_conductance_us(std::numeric_limits<double>::infinity()), 5.0);
  // 512 counts: 512 * 5 / 1023 = 2.502444 V; the firmware-bridge conversion gives G = 1 / R with
  // R = 10k (5 - V) / V = 9980.47 Ohm -> 100.1957 uS, and the voltage of that G matches.
  EXPECT_NEAR(divider_volts_from_adc(512), 2.502444, 1e-6);
  EXPECT_NEAR(divider_volts_from_conductance_us(firmware_bridge::conductance_us_from_adc(512)),
              divider_volts_from_adc(512), 1e-9);
}

TEST(Pchip, TwoPointsInterpolateLinearlyAndHoldOutside) {
  const std::vector<double> x{0.0, 10.0}, y{1.0, 2.0};
  std::vector<double> s(2);
  pchip_slopes(x, y, s);
  EXPECT_NEAR(pchip_eval(x, y, s, 5.0), 1.5, 1e-12);  // midway
  EXPECT_DOUBLE_EQ(pchip_eval(x, y, s, -3.0), 1.0);
  EXPECT_DOUBLE_EQ(pchip_eval(x, y, s, 30.0), 2.0);
}

TEST(Pchip, DoesNotOvershootFlatDataAndIsMonotoneBetweenRisingPoints) {
  // (0,0) (1,1) (2,1): the slope at x = 1 is 0 (a local extremum of the secants) and the end
  // slope at 2 is 0, so the interpolant is exactly 1 on [1, 2] (a cubic spline would bulge).
  const std::vector<double> x{0.0, 1.0, 2.0}, y{0.0, 1.0, 1.0};
  std::vector<double> s(3);
  pchip_slopes(x, y, s);
  for (int k = 0; k <= 10; ++k) EXPECT_NEAR(pchip_eval(x, y, s, 1.0 + 0.1 * k), 1.0, 1e-12);
  // Gains at three load points (1, 5, 10 N): rising data -> rising interpolant, within range.
  const std::vector<double> load{1.0, 5.0, 10.0}, gain{0.8, 1.0, 1.25};
  std::vector<double> gs(3);
  pchip_slopes(load, gain, gs);
  double previous = pchip_eval(load, gain, gs, 1.0);
  for (int k = 1; k <= 90; ++k) {
    const double g = pchip_eval(load, gain, gs, 1.0 + 0.1 * k);
    EXPECT_GE(g, previous - 1e-15);
    EXPECT_LE(g, 1.25);
    previous = g;
  }
}

TEST(Calibration, DefaultIsTable44CurvesTable45AssignmentAndTableA01GainsAt157N) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  const CalibrationSet cal = CalibrationSet::from_mat(spec);
  ASSERT_EQ(cal.sensor_count(), 72u);
  ASSERT_EQ(cal.load_point_count(), 1u);
  EXPECT_DOUBLE_EQ(cal.load_points_n[0], 1.57);
  EXPECT_EQ(cal.curves[static_cast<std::size_t>(cal.curve_of_sensor[0])].name, "F3");  // ID 1
  EXPECT_DOUBLE_EQ(cal.gain(0, 0), 0.31);
  // F5 = 0.0338 G + 8.99e-6 G^2 - 3.62e-8 G^3 peaks where 0.0338 + 1.798e-5 G - 1.086e-7 G^2 = 0:
  // G = (1.798e-5 + sqrt(1.798e-5^2 + 4 * 1.086e-7 * 0.0338)) / (2 * 1.086e-7) = 646.6 uS.
  EXPECT_NEAR(cal.curves[4].valid_max_conductance_us, 646.6, 0.5);
}

TEST(Calibration, CurveInversionFindsTheConductanceOfAForce) {
  const CalibrationSet cal = CalibrationSet::from_mat(mat::MatSpec::thesis());
  for (const CurveCalibration& c : cal.curves) {
    for (const double f : {0.2, 1.57, 5.0, 12.0}) {
      const double g = c.conductance_us_for(f);
      EXPECT_NEAR(c.force_n(g), f, 1e-9) << c.name;
    }
  }
  // Beyond the curve's maximum the inversion clamps to the valid end.
  EXPECT_DOUBLE_EQ(cal.curves[4].conductance_us_for(1000.0),
                   cal.curves[4].valid_max_conductance_us);
}

TEST(Pipeline, PressureIsGainTimesCurveForceOverActiveArea) {
  PressurePipeline pipeline(mat::MatSpec::thesis(), no_creep());
  const PressureMap& map = pipeline.process_conductance(uniform_frame(100.0), 0.0);
  // Sensor 2: curve F2, gain 0.53. F2(100) = 0.0162*100 - 4.29e-6*1e4 + 8.64e-9*1e6
  //   = 1.62 - 0.0429 + 0.00864 = 1.58574 N; F = 0.53 * 1.58574 = 0.8404422 N;
  //   p = F / 1.69e-4 m^2 = 4973.03 Pa = 4.97303 kPa (Eq. 3-12).
  EXPECT_NEAR(map.force_n[1], 0.8404422, 1e-6);
  EXPECT_NEAR(map.pressure_kpa[1], 0.8404422 / 1.69e-4 / 1000.0, 1e-9);
  EXPECT_EQ(map.flags[1], 0);
  // The grid view: sensor 2 sits at row 11, col 1.
  EXPECT_DOUBLE_EQ(map.grid_kpa(11, 1), map.pressure_kpa[1]);
}

TEST(Pipeline, ConductanceBeyondTheCurvesValidRangeIsClampedAndFlaggedSaturated) {
  PressurePipeline pipeline(mat::MatSpec::thesis(), no_creep());
  const CalibrationSet& cal = pipeline.calibration();
  // Sensor 16 uses F5 (valid to ~646.6 uS) with gain 0.89.
  const PressureMap& map = pipeline.process_conductance(uniform_frame(1000.0), 0.0);
  const double at_end = cal.curves[4].force_n(cal.curves[4].valid_max_conductance_us);  // ~15.8 N
  EXPECT_NEAR(map.force_n[15], 0.89 * at_end, 1e-9);
  EXPECT_TRUE(map.flags[15] & kFlagSaturated);
  EXPECT_TRUE(map.valid(15));  // saturated is a warning, not an exclusion
}

TEST(Pipeline, LoadDependentGainsAreSolvedAtTheTrueLoad) {
  // Gains at 1, 5 and 10 N. A sensor whose gain at load F is N(F) reads the curve force F / N(F)
  // (the simulator's convention); the pipeline must return F itself, also between load points.
  const mat::MatSpec spec = mat::MatSpec::thesis();
  CalibrationSet cal = CalibrationSet::from_mat(spec);
  cal.load_points_n = {1.0, 5.0, 10.0};
  cal.gains.clear();
  for (std::size_t i = 0; i < kN; ++i) cal.gains.insert(cal.gains.end(), {0.8, 1.0, 1.25});
  const std::vector<double> load{1.0, 5.0, 10.0}, gain{0.8, 1.0, 1.25};
  std::vector<double> slope(3);
  pchip_slopes(load, gain, slope);
  PressurePipeline pipeline(spec, cal, no_creep());
  const CurveCalibration& f2 = cal.curves[1];  // sensor 2's curve
  double t = 0;
  for (const double f_true : {0.5, 1.0, 3.0, 5.0, 7.5, 10.0, 12.0}) {
    const double n = pchip_eval(load, gain, slope, f_true);
    std::vector<float> frame = uniform_frame(10.0);
    const double g = f2.conductance_us_for(f_true / n);
    frame[1] = static_cast<float>(g);
    const PressureMap& map = pipeline.process_conductance(frame, t += 40);
    // Float input: the conductance is rounded to ~7 digits, so allow 1e-5 relative.
    EXPECT_NEAR(map.force_n[1], f_true, 1e-5 * f_true) << "f_true " << f_true;
  }
}

TEST(Pipeline, HysteresisTermIsOffByDefaultAndAddsEq349WhenConfigured) {
  SensingConfig config = no_creep();
  EXPECT_FALSE(config.hysteresis.enabled);
  PressurePipeline plain(mat::MatSpec::thesis(), config);
  config.hysteresis.enabled = true;
  config.hysteresis.b_n = {0.1, 0.0, 0.0, 0.0, 0.0};  // a constant +0.1 N before the gain
  PressurePipeline with_h(mat::MatSpec::thesis(), config);
  const double f0 = plain.process_conductance(uniform_frame(100.0), 0).force_n[1];
  const double f1 = with_h.process_conductance(uniform_frame(100.0), 0).force_n[1];
  EXPECT_NEAR(f1 - f0, 0.53 * 0.1, 1e-12);  // gain 0.53 x 0.1 N
}

TEST(CreepGate, HoldsASlowRampAndPassesAFastStep) {
  SensingConfig literal;
  literal.creep.max_held_drift_fraction = 0;  // the thesis's gate alone, no drift bound
  PressurePipeline pipeline(mat::MatSpec::thesis(), literal);  // 0.2 V/s over 250 ms
  // Ramp 0.05 V/s from 2.0 V, a frame every 40 ms for 3 s: over the 250 ms window the voltage
  // moves 0.0125 V -> 0.05 V/s < 0.2 V/s, so every frame after the first keeps the first value.
  const double first =
      pipeline.process_conductance(uniform_frame(conductance_for_volts(2.0)), 0).pressure_kpa[1];
  for (int k = 1; k <= 75; ++k) {
    const double t = 40.0 * k;
    const PressureMap& map =
        pipeline.process_conductance(uniform_frame(conductance_for_volts(2.0 + 0.05e-3 * t)), t);
    ASSERT_TRUE(map.flags[1] & kFlagCreepHeld) << "frame " << k;
    ASSERT_DOUBLE_EQ(map.pressure_kpa[1], first);
  }
  // Step to 3.0 V in one frame: (3.0 - 2.14) V over 0.25 s = 3.4 V/s -> passes at once.
  const PressureMap& map =
      pipeline.process_conductance(uniform_frame(conductance_for_volts(3.0)), 3040);
  EXPECT_FALSE(map.flags[1] & kFlagCreepHeld);
  PressurePipeline reference(mat::MatSpec::thesis(), no_creep());
  EXPECT_DOUBLE_EQ(
      map.pressure_kpa[1],
      reference.process_conductance(uniform_frame(conductance_for_volts(3.0)), 0).pressure_kpa[1]);
}

TEST(CreepGate, HoldsSlowDriftWithinTheCreepBoundButFollowsASlowRealLoadChange) {
  PressurePipeline pipeline(mat::MatSpec::thesis());  // default: 4 % of the held voltage
  // 0.05 V/s from 2.0 V (a slow lumbar inflation): held while within 4 % (0.08 V, 1.6 s)...
  pipeline.process_conductance(uniform_frame(conductance_for_volts(2.0)), 0);
  for (int k = 1; k <= 37; ++k) {  // to 1.48 s: +0.074 V
    const double t = 40.0 * k;
    ASSERT_TRUE(
        pipeline.process_conductance(uniform_frame(conductance_for_volts(2.0 + 0.05e-3 * t)), t)
            .flags[1] &
        kFlagCreepHeld)
        << "frame " << k;
  }
  // ...then let through once the change exceeds what creep can explain (+0.085 V at 1.72 s).
  const PressureMap& map = pipeline.process_conductance(
      uniform_frame(conductance_for_volts(2.0 + 0.05e-3 * 1720)), 1720);
  EXPECT_FALSE(map.flags[1] & kFlagCreepHeld);
}

TEST(CreepGate, SwitchedOffFollowsTheRamp) {
  PressurePipeline pipeline(mat::MatSpec::thesis(), no_creep());
  const double first =
      pipeline.process_conductance(uniform_frame(conductance_for_volts(2.0)), 0).pressure_kpa[1];
  const PressureMap& map =
      pipeline.process_conductance(uniform_frame(conductance_for_volts(2.15)), 3000);
  EXPECT_EQ(map.creep_held_count, 0);
  EXPECT_GT(map.pressure_kpa[1], first);
}

TEST(CreepGate, FrameToFrameWindowIsTheLiteralEq340) {
  SensingConfig config;
  config.creep.window_ms = 0;  // dV/dt between consecutive frames
  PressurePipeline pipeline(mat::MatSpec::thesis(), config);
  pipeline.process_conductance(uniform_frame(conductance_for_volts(2.0)), 0);
  // +0.004 V in 40 ms = 0.1 V/s: creep, held.
  EXPECT_TRUE(
      pipeline.process_conductance(uniform_frame(conductance_for_volts(2.004)), 40).flags[0] &
      kFlagCreepHeld);
  // +0.02 V in 40 ms = 0.5 V/s: a load change, passed.
  EXPECT_FALSE(
      pipeline.process_conductance(uniform_frame(conductance_for_volts(2.024)), 80).flags[0] &
      kFlagCreepHeld);
}

TEST(CreepGate, TimeGoingBackwardsRestartsTheHistory) {
  PressurePipeline pipeline(mat::MatSpec::thesis());
  pipeline.process_conductance(uniform_frame(100.0), 1000);
  const PressureMap& map = pipeline.process_conductance(uniform_frame(101.0), 500);
  EXPECT_EQ(map.status, FrameStatus::kTimeReset);
  EXPECT_EQ(map.creep_held_count, 0);
}

TEST(Pipeline, V1CountsUseTheDividerEquation) {
  PressurePipeline pipeline(mat::MatSpec::thesis(), no_creep());
  std::array<std::uint16_t, kN> adc{};
  adc.fill(512);
  firmware_bridge::BoardFrame frame;
  frame.protocol = firmware_bridge::Protocol::kV1;
  frame.fsr_adc = adc;
  const PressureMap& map = pipeline.process(frame, 0);
  const CalibrationSet& cal = pipeline.calibration();
  // 512 counts -> 100.1957 uS; sensor 2: 0.53 * F2(100.1957).
  EXPECT_NEAR(map.force_n[1],
              0.53 * cal.curves[1].force_n(firmware_bridge::conductance_us_from_adc(512)), 1e-12);
}

TEST(Pipeline, RejectsACalibrationForAnotherMat) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  CalibrationSet cal = CalibrationSet::from_mat(spec);
  cal.curve_of_sensor.pop_back();
  cal.gains.pop_back();
  EXPECT_THROW(PressurePipeline(spec, cal, SensingConfig{}), CalibrationError);
}
