// The simulated seat against the thesis: Table 6-2's "before" column, the air-springs' effect on
// BRD%, the sensors' range and saturation, the pneumatics' time scale, flight and faults.
#include "sim/seat_model.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "firmware_bridge/board_frame.hpp"
#include "firmware_bridge/electrical.hpp"

namespace fb = firmware_bridge;

namespace {

constexpr std::uint8_t kInflate = fb::kValveInlet | fb::kValveFill1 | fb::kValveFill2;
constexpr std::uint8_t kDeflate = fb::kValveVent1 | fb::kValveVent2;

sim::SeatConfig seated(const char* who, double recline = 100.0) {
  sim::SeatConfig c;
  c.passenger = sim::Passenger::preset(who);
  c.recline_deg = recline;
  return c;
}

// Runs for t_s in steps of dt_s; bounded by construction.
void run(sim::SeatModel& seat, double t_s, const sim::ActuatorState& a, double dt_s = 0.04) {
  const int steps = static_cast<int>(std::lround(t_s / dt_s));
  for (int i = 0; i < steps; ++i) seat.step(dt_s, a);
}

TEST(SeatModel, m50_at_100_deg_matches_table_6_2_before_within_30_percent) {
  sim::SeatModel seat(seated("m50"), 1);
  const auto& m = seat.truth().metrics;
  // Table 6-2 "before": BRD% 20.49, SD 5.09 kPa, peak 17.99 kPa.
  EXPECT_NEAR(m.brd_percent, 20.49, 0.3 * 20.49);
  EXPECT_NEAR(m.sd_kpa, 5.09, 0.3 * 5.09);
  EXPECT_NEAR(m.peak_kpa, 17.99, 0.3 * 17.99);
  EXPECT_TRUE(seat.truth().solver_converged);
}

TEST(SeatModel, contact_carries_the_link_models_load) {
  for (const char* who : {"f05", "m50", "m95"}) {
    for (double recline : {90.0, 100.0, 111.0, 125.0}) {
      sim::SeatModel seat(seated(who, recline), 1);
      const auto& t = seat.truth();
      const auto load = sim::backrest_load(*seat.passenger(), recline);
      EXPECT_TRUE(t.solver_converged) << who << " " << recline;
      EXPECT_NEAR(t.contact_load_n, load.normal_n, 0.01 * load.normal_n + 0.1)
          << who << " " << recline;
    }
  }
}

TEST(SeatModel, recline_raises_pressures) {
  sim::SeatModel upright(seated("m50", 90), 1);
  sim::SeatModel reclined(seated("m50", 120), 1);
  EXPECT_GT(reclined.truth().mat_load_n, 2.0 * upright.truth().mat_load_n);
  EXPECT_GT(reclined.truth().metrics.peak_kpa, upright.truth().metrics.peak_kpa);
}

struct SweepPoint {
  double kpa, brd, lumbar;
};

std::vector<SweepPoint> sweep(const char* who) {
  sim::SeatModel seat(seated(who), 1);
  std::vector<SweepPoint> out;
  for (int i = 0; i <= 24; ++i) {
    const double kpa = 0.25 * i;
    seat.set_air_spring_gauge_kpa(0, kpa);
    seat.set_air_spring_gauge_kpa(1, kpa);
    const auto& t = seat.truth();
    out.push_back(
        {kpa, t.metrics.brd_percent, t.region_share[static_cast<std::size_t>(mat::Region::kA5)]});
  }
  return out;
}

TEST(SeatModel, inflating_moves_load_to_the_lumbar_region_with_an_optimum_per_passenger) {
  std::vector<double> optimum_kpa;
  bool some_rise_past_optimum = false;
  for (const char* who : {"f05", "m50", "m95"}) {
    const auto points = sweep(who);
    EXPECT_GT(points[12].lumbar, points[0].lumbar + 0.05) << who;  // 3 kPa vs empty
    const auto best =
        std::min_element(points.begin(), points.end(),
                         [](const SweepPoint& a, const SweepPoint& b) { return a.brd < b.brd; });
    EXPECT_LT(best->brd, points[0].brd) << who;  // inflating lowers BRD% at first
    optimum_kpa.push_back(best->kpa);
    const double later_max =
        std::max_element(best, points.end(), [](const SweepPoint& a, const SweepPoint& b) {
          return a.brd < b.brd;
        })->brd;
    if (later_max > 1.2 * best->brd) some_rise_past_optimum = true;
  }
  EXPECT_TRUE(some_rise_past_optimum);
  std::sort(optimum_kpa.begin(), optimum_kpa.end());
  EXPECT_GE(optimum_kpa.back() - optimum_kpa.front(), 0.5);  // the optimum differs between people
}

TEST(SeatModel, normal_sitting_stays_inside_the_calibration_curves) {
  for (const char* who : {"f05", "m50", "m95"}) {
    for (double recline : {90.0, 100.0, 110.0, 125.0}) {
      sim::SeatModel seat(seated(who, recline), 3);
      run(seat, 2.0, {});
      for (int id = 1; id <= 72; ++id) {
        EXPECT_FALSE(seat.fsrs().saturated(id)) << who << " " << recline << " id " << id;
        EXPECT_LE(seat.fsrs().conductance_us(id), seat.fsrs().curve_max_conductance_us(id));
      }
    }
  }
}

TEST(SeatModel, a_sensor_saturates_past_its_curve_and_at_the_polymer_limit) {
  const auto spec = mat::MatSpec::thesis();
  sim::FsrArray fsrs(spec, {.effects = false}, 1);
  // Sensor 16 uses F5, the curve with a maximum (about 15.8 N at 646 uS; thesis data README).
  const int id = 16;
  ASSERT_EQ(spec.curves[static_cast<std::size_t>(spec.sensor(id).curve)].name, "F5");
  const double gain = fsrs.true_gain(id, 1.57);
  std::array<double, 72> forces{};
  forces[id - 1] = 15.0 * gain;
  fsrs.step(0.04, forces);
  EXPECT_FALSE(fsrs.saturated(id));
  forces[id - 1] = 17.0 * gain;
  fsrs.step(0.04, forces);
  EXPECT_TRUE(fsrs.saturated(id));
  EXPECT_GE(fsrs.conductance_us(id), fsrs.curve_max_conductance_us(id));
  EXPECT_NEAR(fsrs.curve_max_conductance_us(id), 646.8, 1.0);
  // Above 689 kPa on the active area (116 N) the reading no longer changes.
  forces[id - 1] = 150.0;
  fsrs.step(0.04, forces);
  const double at150 = fsrs.conductance_us(id);
  forces[id - 1] = 300.0;
  fsrs.step(0.04, forces);
  EXPECT_DOUBLE_EQ(fsrs.conductance_us(id), at150);
}

TEST(SeatModel, a_sensor_with_gain_n_reads_the_conductance_its_curve_gives_for_f_over_n) {
  const auto spec = mat::MatSpec::thesis();
  sim::FsrArray fsrs(spec, {.effects = false}, 1);
  std::array<double, 72> forces{};
  forces.fill(2.0);
  fsrs.step(0.04, forces);
  for (const auto& s : spec.sensors) {
    const auto& curve = spec.curves[static_cast<std::size_t>(s.curve)];
    const double g = fsrs.conductance_us(s.id);
    EXPECT_NEAR(curve.force_n(g) * s.normalization_gain, 2.0, 0.01) << s.id;
  }
}

TEST(SeatModel, sensor_effects_stay_at_table_a_0_2_magnitudes) {
  const auto spec = mat::MatSpec::thesis();
  sim::FsrArray ideal(spec, {.effects = false}, 5);
  sim::FsrArray real(spec, {}, 5);
  std::array<double, 72> forces{};
  forces.fill(2.0);
  // Load for two minutes: creep adds up to 4 %, hysteresis +-4 %, linearity up to 7 %, wander.
  for (int i = 0; i < 3000; ++i) {
    ideal.step(0.04, forces);
    real.step(0.04, forces);
  }
  for (int id = 1; id <= 72; ++id) {
    const double ratio = real.conductance_us(id) / ideal.conductance_us(id);
    EXPECT_GT(ratio, 0.80) << id;
    EXPECT_LT(ratio, 1.25) << id;
  }
}

TEST(SeatModel, results_are_reproducible_from_the_seed) {
  sim::SeatModel a(seated("m50"), 77);
  sim::SeatModel b(seated("m50"), 77);
  sim::SeatModel c(seated("m50"), 78);
  bool differs = false;
  for (int i = 0; i < 50; ++i) {
    const sim::ActuatorState act{.valves = kInflate, .compressor_volts = 10};
    a.step(0.04, act);
    b.step(0.04, act);
    c.step(0.04, act);
    EXPECT_EQ(a.sample().fsr_adc, b.sample().fsr_adc);
    EXPECT_EQ(a.sample().pressure_adc, b.sample().pressure_adc);
    differs = differs || a.sample().fsr_adc != c.sample().fsr_adc;
  }
  EXPECT_TRUE(differs);
}

TEST(SeatModel, a_step_to_full_pressure_takes_seconds_not_milliseconds) {
  sim::SeatModel seat(seated("m50"), 1);
  const sim::ActuatorState inflate{.valves = kInflate, .compressor_volts = 15};
  run(seat, 0.2, inflate);
  EXPECT_LT(seat.truth().air_springs[1].gauge_kpa, 1.0);
  double t = 0.2;
  while (seat.truth().air_springs[1].gauge_kpa < 6.0 && t < 120.0) {
    seat.step(0.04, inflate);
    t += 0.04;
  }
  EXPECT_GT(t, 3.0);
  EXPECT_LT(t, 60.0);
  // Venting brings it back down within seconds (the body pressing on it helps).
  run(seat, 20.0, {.valves = kDeflate});
  EXPECT_LT(seat.truth().air_springs[1].gauge_kpa, 0.5);
}

TEST(SeatModel, thesis_inflate_raises_air_spring_1_within_5_s) {
  // What firmware-bridge/tests/serial_link_test.cpp relies on: > 10 ADC counts (1.25 kPa).
  sim::SeatModel seat(seated("m50"), 1);
  const int before = seat.sample().pressure_adc[1];
  run(seat, 5.0, {.valves = kInflate, .compressor_volts = 15});
  EXPECT_GT(seat.sample().pressure_adc[1] - before, 10);
  EXPECT_NEAR(fb::pressure_kpa_from_adc(seat.sample().pressure_adc[0]), 101.325, 0.5);
  EXPECT_NEAR(fb::supply_volts_from_adc(seat.sample().supply_adc), 20.0, 0.3);
}

TEST(SeatModel, closed_air_springs_follow_the_gas_law_as_the_cabin_climbs) {
  const sim::SeatScenarioEvent flight{
      .t_s = 0, .name = "flight", .params = {{"ground_s", "0"}, {"cruise_s", "3000"}}};
  // Seated, part full: the same gas takes more room at the lower cabin pressure.
  sim::SeatConfig c = seated("m50");
  c.initial_gauge_kpa = {2.0, 2.0};
  sim::SeatModel seat(c, 1);
  const double volume_before = seat.truth().air_springs[0].volume_m3;
  seat.apply(flight);
  run(seat, 1800.0, {}, 0.5);  // the climb takes ~14 min at 500 ft/min
  EXPECT_NEAR(seat.truth().cabin_kpa, 77.9, 0.1);
  EXPECT_GT(seat.truth().air_springs[0].volume_m3, 1.1 * volume_before);
  EXPECT_GT(seat.truth().air_springs[0].gauge_kpa, 1.9);
  // Empty seat, nearly full air-springs: the membrane is taut, so the gauge pressure climbs.
  sim::SeatConfig e;
  e.passenger.reset();
  e.initial_gauge_kpa = {6.0, 6.0};
  sim::SeatModel empty(e, 1);
  empty.apply(flight);
  run(empty, 1800.0, {}, 0.5);
  EXPECT_GT(empty.truth().air_springs[0].gauge_kpa, 9.0);
}

TEST(SeatModel, rapid_decompression_drops_the_cabin_below_the_safety_limit_in_seconds) {
  sim::SeatModel seat(seated("m50"), 1);
  seat.apply(
      {.t_s = 0, .name = "rapid_decompression", .params = {{"final_kpa", "25"}, {"tau_s", "2"}}});
  run(seat, 6.0, {});
  EXPECT_LT(seat.truth().cabin_kpa, 55.2);
  EXPECT_LT(fb::pressure_kpa_from_adc(seat.sample().pressure_adc[0]), 55.2);
}

TEST(SeatModel, faults_show_in_the_raw_readings) {
  sim::SeatModel seat(seated("m50"), 1);
  int loaded = 0;
  for (int id = 1; id <= 72 && loaded == 0; ++id) {
    if (seat.truth().force_n[static_cast<std::size_t>(id - 1)] > 0.5) loaded = id;
  }
  ASSERT_GT(loaded, 0);
  const int open_id = loaded == 1 ? 2 : 1;
  seat.apply({.t_s = 0, .name = "sensor_dead", .params = {{"id", std::to_string(loaded)}}});
  seat.apply({.t_s = 0, .name = "sensor_short", .params = {{"id", std::to_string(open_id)}}});
  seat.apply({.t_s = 0, .name = "supply_volts", .params = {{"volts", "25.5"}}});
  seat.apply({.t_s = 0, .name = "cabin_sensor_drift", .params = {{"kpa_per_min", "2"}}});
  run(seat, 60.0, {}, 0.1);
  const auto raw = seat.sample();
  EXPECT_EQ(raw.fsr_adc[static_cast<std::size_t>(loaded - 1)], 0);
  EXPECT_EQ(raw.fsr_adc[static_cast<std::size_t>(open_id - 1)], fb::kAdcFullScale);
  EXPECT_NEAR(fb::supply_volts_from_adc(raw.supply_adc), 25.5, 0.3);
  EXPECT_NEAR(fb::pressure_kpa_from_adc(raw.pressure_adc[0]) - seat.truth().cabin_kpa, 2.0, 0.4);
}

TEST(SeatModel, a_drifting_sensor_reads_ever_higher) {
  sim::SeatModel seat(seated("m50"), 1);
  int id = 0;
  for (int i = 1; i <= 72 && id == 0; ++i) {
    if (seat.truth().force_n[static_cast<std::size_t>(i - 1)] > 0.5) id = i;
  }
  ASSERT_GT(id, 0);
  run(seat, 1.0, {});
  const double before = seat.fsrs().conductance_us(id);
  seat.apply({.t_s = 0,
              .name = "sensor_drift",
              .params = {{"id", std::to_string(id)}, {"percent_per_min", "10"}}});
  run(seat, 120.0, {}, 0.1);
  EXPECT_GT(seat.fsrs().conductance_us(id), 1.15 * before);
}

TEST(SeatModel, a_leaking_air_spring_loses_pressure) {
  sim::SeatConfig c = seated("m50");
  c.initial_gauge_kpa = {3.0, 3.0};
  sim::SeatModel seat(c, 1);
  seat.apply({.t_s = 0, .name = "air_spring_leak", .params = {{"spring", "2"}, {"tau_s", "2"}}});
  run(seat, 120.0, {}, 0.1);
  EXPECT_LT(seat.truth().air_springs[1].gauge_kpa, seat.truth().air_springs[0].gauge_kpa - 1.0);
  EXPECT_GT(seat.truth().air_springs[0].gauge_kpa, 2.5);  // the normal leak is small
}

TEST(SeatModel, leaving_unloads_the_mat_and_sitting_down_loads_it_again) {
  sim::SeatModel seat(seated("m50"), 1);
  seat.leave();
  run(seat, 1.0, {});
  EXPECT_FALSE(seat.truth().seated);
  EXPECT_EQ(seat.truth().metrics.active_elements, 0);
  for (const auto adc : seat.sample().fsr_adc) EXPECT_EQ(adc, 0);
  seat.sit_down(sim::Passenger::preset("f05"), sim::Posture::kUpright);
  run(seat, 0.4, {});
  const double partial = seat.truth().contact_load_n;
  run(seat, 1.0, {});
  EXPECT_GT(seat.truth().contact_load_n, partial);
  EXPECT_NEAR(seat.truth().contact_load_n, sim::backrest_load(*seat.passenger(), 100).normal_n,
              1.0);
}

TEST(SeatModel, shifting_sideways_moves_the_load_to_one_side) {
  sim::SeatModel seat(seated("m50"), 1);
  seat.set_across_shift_m(0.04);
  run(seat, 0.1, {});
  double left = 0, right = 0;
  for (const auto& s : seat.config().mat.sensors) {
    const double f = seat.truth().force_n[static_cast<std::size_t>(s.id - 1)];
    (s.col < 3 ? left : right) += f;
  }
  EXPECT_GT(right, 2.0 * left);
}

TEST(PressureMetrics, brd_follows_eq_3_37) {
  // Active: 2, 4, 6 kPa (mean 4): sum (p - mean)^2 = 8; BRD = 8 / (4 * 3 * 16) * 100 = 4.1667 %.
  const std::vector<double> p{0.0, 2.0, 4.0, 6.0, 0.1};
  const auto m = sim::pressure_metrics(p, 0.0032);
  EXPECT_EQ(m.active_elements, 3);
  EXPECT_NEAR(m.brd_percent, 8.0 / (4 * 3 * 16) * 100, 1e-12);
  EXPECT_NEAR(m.mean_kpa, 4.0, 1e-12);
  EXPECT_NEAR(m.sd_kpa, std::sqrt(8.0 / 3), 1e-12);
  EXPECT_NEAR(m.contact_area_m2, 3 * 0.0032, 1e-15);
  EXPECT_EQ(m.peak_kpa, 6.0);
  EXPECT_EQ(sim::pressure_metrics(std::vector<double>{0.0, 0.1}, 1.0).brd_percent, 0.0);
}

}  // namespace
