// Anthropometry (thesis Tables 3-3, 3-4, A-0-5) and the link model's backrest load (§3.1.2).
#include "sim/passenger.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

namespace {

TEST(Passenger, presets_span_f05_to_m95_in_mass_and_stature) {
  const auto f05 = sim::Passenger::preset("f05");
  const auto m50 = sim::Passenger::preset("m50");
  const auto m95 = sim::Passenger::preset("m95");
  EXPECT_LT(f05.mass_kg, m50.mass_kg);
  EXPECT_LT(m50.mass_kg, m95.mass_kg);
  EXPECT_LT(f05.stature_m, m50.stature_m);
  EXPECT_LT(m50.stature_m, m95.stature_m);
  // Table A-0-5 / A-0-6 totals for the American male.
  EXPECT_NEAR(m95.mass_kg, 101.83, 0.01);
  EXPECT_NEAR(m50.mass_kg, 86.19, 0.01);
  EXPECT_NEAR(sim::Passenger::preset("m05").mass_kg, 68.60, 0.01);
}

TEST(Passenger, segment_shares_follow_table_a_0_6_and_sum_to_one) {
  const auto m95 = sim::Passenger::preset("m95");
  EXPECT_NEAR(m95.share_upper_back, 0.4181, 5e-4);
  EXPECT_NEAR(m95.share_lumbar, 0.2236, 5e-4);
  EXPECT_NEAR(m95.share_thigh, 0.2416, 5e-4);
  EXPECT_NEAR(m95.share_leg, 0.1167, 5e-4);
  for (const char* name : {"f05", "f50", "m05", "m50", "m95", "f95"}) {
    const auto p = sim::Passenger::preset(name);
    EXPECT_NEAR(p.share_upper_back + p.share_lumbar + p.share_thigh + p.share_leg, 1.0, 1e-12);
  }
  // Table 3-3 link lengths for the 95th percentile male.
  EXPECT_NEAR(m95.lumbar_link_m, 0.297, 1e-3);
  EXPECT_NEAR(m95.upper_back_link_m, 0.394, 1e-3);
}

TEST(Passenger, unknown_names_and_percentiles_are_rejected) {
  EXPECT_THROW(sim::Passenger::preset("x50"), std::invalid_argument);
  EXPECT_THROW(sim::Passenger::preset("m"), std::invalid_argument);
  EXPECT_THROW(sim::Passenger::make(sim::Sex::kMale, 0.0), std::invalid_argument);
}

TEST(Passenger, recline_raises_the_backrest_load_and_tilts_the_pan_by_eq_3_36) {
  const auto p = sim::Passenger::preset("m50");
  double previous = 0;
  for (double recline = 90; recline <= 125; recline += 5) {
    const auto load = sim::backrest_load(p, recline);
    EXPECT_GT(load.normal_n, previous) << recline;
    previous = load.normal_n;
    EXPECT_NEAR(load.pan_angle_deg, -0.61 * recline + 57.1, 1e-12);
    EXPECT_NEAR(load.pelvis_angle_deg, 17.0 / 18.0 * (recline - 90), 1e-12);
    // The centre of pressure lies between the hip and the shoulders.
    EXPECT_GT(load.centre_of_pressure_above_seat_m, p.hip_height_m);
    EXPECT_LT(load.centre_of_pressure_above_seat_m,
              p.hip_height_m + p.lumbar_link_m + p.upper_back_link_m);
  }
  // Zero shear on the backrest: at 125 deg it carries the trunk's weight times sin(35 + lean).
  const auto at125 = sim::backrest_load(p, 125);
  EXPECT_GT(at125.normal_n, 0.5 * (p.share_upper_back + p.share_lumbar) * p.weight_n());
}

TEST(Passenger, slouching_loads_the_backrest_more_and_flattens_the_lumbar_hollow) {
  const auto p = sim::Passenger::preset("m50");
  EXPECT_GT(sim::backrest_load(p, 100, sim::Posture::kSlouched).normal_n,
            sim::backrest_load(p, 100, sim::Posture::kUpright).normal_n);
  const double y = p.lumbar_height_m;
  EXPECT_LT(p.back_protrusion_m(0.04, y, sim::Posture::kUpright),
            p.back_protrusion_m(0.04, y, sim::Posture::kSlouched));
}

TEST(Passenger, lumbar_hollow_depth_and_height_vary_between_people) {
  const auto f05 = sim::Passenger::preset("f05");
  const auto m95 = sim::Passenger::preset("m95");
  EXPECT_GT(f05.lumbar_depth_m, m95.lumbar_depth_m);
  EXPECT_LT(f05.lumbar_height_m, m95.lumbar_height_m);
  // The hollow is the deepest point between the sacrum and the shoulder blades.
  for (const auto& p : {f05, m95}) {
    const double at_hollow = p.back_protrusion_m(0.04, p.lumbar_height_m, sim::Posture::kUpright);
    EXPECT_LT(at_hollow, p.back_protrusion_m(0.04, p.kyphosis_height_m, sim::Posture::kUpright));
    EXPECT_LT(at_hollow, p.back_protrusion_m(0.04, 0.07 * p.stature_m, sim::Posture::kUpright));
    EXPECT_NEAR(p.back_protrusion_m(0.0, p.lumbar_height_m, sim::Posture::kUpright),
                -p.lumbar_depth_m - p.spine_groove_m, 1e-9);
  }
  EXPECT_EQ(f05.back_protrusion_m(0.5, 0.3, sim::Posture::kUpright), -1.0);  // off the back
}

}  // namespace
