// Per-frame comfort metrics on hand-made maps, the Table 3-1 box distance, and time above the
// physiological thresholds.
#include "sensing/metrics.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numeric>
#include <vector>

#include "mat/mat_spec.hpp"
#include "sensing/pressure_map.hpp"

using namespace seat_agent;

namespace {

Metrics metrics_of(const mat::MatSpec& spec, const std::vector<double>& pressure_kpa) {
  PressureMap map = make_pressure_map(spec);
  set_pressures(spec, pressure_kpa, 0.0, map);
  return compute_metrics(spec, MetricsConfig{}, map);
}

}  // namespace

TEST(Metrics, BrdSdAndCvOfFourActiveElements) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  std::vector<double> p(72, 0.0);
  p[0] = 2, p[1] = 4, p[2] = 6, p[3] = 8;
  const Metrics m = metrics_of(spec, p);
  // e_a = 4, mean = 5, sum (p - 5)^2 = 9 + 1 + 1 + 9 = 20.
  // BRD% = 20 / (4 * 4 * 25) * 100 = 5 %; SD = sqrt(20 / 4) = 2.2361; CV = 2.2361 / 5 = 44.72 %.
  EXPECT_EQ(m.active_count, 4);
  EXPECT_NEAR(m.brd_percent, 5.0, 1e-12);
  EXPECT_NEAR(m.mean_kpa, 5.0, 1e-12);
  EXPECT_NEAR(m.sd_kpa, std::sqrt(5.0), 1e-12);
  EXPECT_NEAR(m.cv_percent, std::sqrt(5.0) / 5.0 * 100.0, 1e-12);
  EXPECT_DOUBLE_EQ(m.peak_kpa, 8.0);
  EXPECT_EQ(m.peak_sensor_id, 4);
  // A_c = e_a A_e = 4 * 0.04 m * 0.08 m = 0.0128 m^2 (Eq. 3-23/24).
  EXPECT_NEAR(m.contact_area_m2, 0.0128, 1e-15);
}

TEST(Metrics, ElementsBelowTheActiveThresholdDoNotCount) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  std::vector<double> p(72, 0.5);  // below 0.592 kPa (0.1 N on 1.69e-4 m^2)
  p[10] = 10.0;
  const Metrics m = metrics_of(spec, p);
  EXPECT_EQ(m.active_count, 1);
  EXPECT_DOUBLE_EQ(m.brd_percent, 0.0);
}

TEST(Metrics, NoContactGivesZerosAndNoContactFlag) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  const Metrics m = metrics_of(spec, std::vector<double>(72, 0.0));
  EXPECT_FALSE(m.has_contact);
  EXPECT_EQ(m.active_count, 0);
  EXPECT_DOUBLE_EQ(m.brd_percent, 0.0);
}

TEST(Metrics, CentreOfPressureOfAUniformMapIsTheMiddleOfTheGrid) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  const Metrics m = metrics_of(spec, std::vector<double>(72, 5.0));
  // Columns 0..5 at 8 cm: middle 2.5 * 0.08 = 0.20 m; rows 0..11 at 4 cm: 5.5 * 0.04 = 0.22 m.
  EXPECT_NEAR(m.cop_x_m, 0.20, 1e-12);
  EXPECT_NEAR(m.cop_y_m, 0.22, 1e-12);
}

TEST(Metrics, RegionSharesSumToOneAndExcludedSensorsAreImputedAtTheRegionMean) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  std::vector<double> p(72);
  for (std::size_t i = 0; i < p.size(); ++i) p[i] = 1.0 + static_cast<double>(i % 7);
  const Metrics m = metrics_of(spec, p);
  EXPECT_NEAR(std::accumulate(m.region_share.begin(), m.region_share.end(), 0.0), 1.0, 1e-12);
  // Uniform map: A5 (rows 0..4, cols 1..4: 20 sensors) carries 20 / 72 of the load, with or
  // without one of its sensors excluded (sensor 60 at row 3, col 3).
  std::vector<double> uniform(72, 5.0);
  const Metrics all = metrics_of(spec, uniform);
  uniform[59] = std::numeric_limits<double>::quiet_NaN();
  const Metrics one_out = metrics_of(spec, uniform);
  const auto a5 = static_cast<std::size_t>(mat::Region::kA5);
  EXPECT_NEAR(all.region_share[a5], 20.0 / 72.0, 1e-12);
  EXPECT_NEAR(one_out.region_share[a5], 20.0 / 72.0, 1e-12);
  EXPECT_EQ(one_out.region_valid_count[a5], 19);
}

TEST(Metrics, PeakPressureIndexAndDispersionIndexUseThePeaksNeighbourhood) {
  const mat::MatSpec spec = mat::MatSpec::thesis();
  std::vector<double> p(72, 0.0);
  // Peak 12 kPa at sensor 60 (row 3, col 3), 6 kPa at its right neighbour (row 3, col 4:
  // sensor 59), 3 kPa far away at sensor 1 (row 11).
  p[59] = 12, p[58] = 6, p[0] = 3;
  const Metrics m = metrics_of(spec, p);
  // 3 x 3 window around the peak: 9 valid elements summing 18 -> PPI = 2 kPa;
  // DI = 18 / 21 = 85.71 %.
  EXPECT_NEAR(m.ppi_kpa, 2.0, 1e-12);
  EXPECT_NEAR(m.dispersion_index_percent, 18.0 / 21.0 * 100.0, 1e-12);
}

TEST(BoxDistance, IsZeroInsideTheRenormalisedZenkBox) {
  // k = (0.10, 0.02, 0.02, 0.30, 0.30) is in the Zenk box; its backrest shares are k / 0.74.
  RegionArray s{0.10 / 0.74, 0.02 / 0.74, 0.02 / 0.74, 0.30 / 0.74, 0.30 / 0.74};
  const BoxFit fit = fit_box(s, zenk_2008_box());
  EXPECT_NEAR(fit.distance, 0.0, 1e-12);
  for (std::size_t r = 0; r < s.size(); ++r) EXPECT_NEAR(fit.nearest_share[r], s[r], 1e-12);
}

TEST(BoxDistance, AllLoadOnTheLumbarIsThisFarFromZenk) {
  // s = (0, 0, 0, 0, 1). For mu in [1/0.90, 1/0.40] the cost is
  // (0.05 mu)^2 + (0.11 mu)^2 + (1 - 0.38 mu)^2, minimal at mu = 0.38 / 0.159 = 2.38994 with
  // cost 0.0918239: distance 0.303025.
  const BoxFit fit = fit_box({0, 0, 0, 0, 1}, zenk_2008_box());
  EXPECT_NEAR(fit.scale, 2.389937, 1e-6);
  EXPECT_NEAR(fit.distance, 0.3030246, 1e-6);
  // Mergl allows more mid-back load, not less: the same split is no closer to it.
  EXPECT_GE(fit_box({0, 0, 0, 0, 1}, mergl_2006_box()).distance, fit.distance - 1e-12);
}

TEST(BoxDistance, AShareInsideMerglButOutsideZenkIsZeroOnlyForMergl) {
  // k = (0.08, 0.01, 0.01, 0.45, 0.30): k4 = 0.45 is inside Mergl (<= 0.50), outside Zenk (0.34).
  const double sum = 0.85;
  RegionArray s{0.08 / sum, 0.01 / sum, 0.01 / sum, 0.45 / sum, 0.30 / sum};
  EXPECT_NEAR(fit_box(s, mergl_2006_box()).distance, 0.0, 1e-12);
  EXPECT_GT(fit_box(s, zenk_2008_box()).distance, 0.01);
}

TEST(Accumulator, CountsTimeAboveEachThresholdWithSampleAndHold) {
  MetricsAccumulator acc;
  const auto a5 = static_cast<std::size_t>(mat::Region::kA5);
  const double peaks[] = {10.0, 10.0, 3.0, 10.0};
  for (int k = 0; k < 4; ++k) {
    Metrics m;
    m.t_ms = 100.0 * k;
    m.region_peak_kpa[a5] = peaks[k];
    acc.add(m);
  }
  // Intervals [0,100) 10 kPa, [100,200) 10 kPa, [200,300) 3 kPa; the last frame has no interval.
  EXPECT_NEAR(acc.seconds_above(mat::Region::kA5, 2), 0.2, 1e-12);  // 8.8 kPa
  EXPECT_NEAR(acc.seconds_above(mat::Region::kA5, 0), 0.2, 1e-12);  // 4.3 kPa
  EXPECT_DOUBLE_EQ(acc.seconds_above(mat::Region::kA5, 3), 0.0);    // 16 kPa
  EXPECT_DOUBLE_EQ(acc.seconds_above(mat::Region::kA1, 0), 0.0);
  EXPECT_NEAR(acc.mat_seconds_above(2), 0.2, 1e-12);
  EXPECT_NEAR(acc.observed_seconds(), 0.3, 1e-12);
}

TEST(Accumulator, ALongGapCountsAtMostMaxGap) {
  MetricsAccumulator acc(/*max_gap_ms=*/500.0);
  Metrics m;
  m.region_peak_kpa[0] = 25.0;
  acc.add(m);
  m.t_ms = 10'000.0;
  acc.add(m);
  EXPECT_NEAR(acc.seconds_above(mat::Region::kA1, 4), 0.5, 1e-12);
}
