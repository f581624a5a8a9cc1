// Cabin pressure from 30 seats, outliers and a drifting sensor; depressurization by level and by
// rate, and not by noise. Timelines run in simulated time at 1 Hz.
#include "hub_core/cabin_pressure.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "hub_core/isa.hpp"

namespace cabin_hub {
namespace {

constexpr double kCruiseCabinKpa = 77.9;  // thesis: cabin pressure in cruise
constexpr int kSeats = 30;
constexpr TimeMs kSecond = 1000;

std::string seat_name(int i) { return std::to_string(1 + i / 6) + static_cast<char>('A' + i % 6); }

// Deterministic noise in [-amplitude, +amplitude] (a fixed LCG, identical on every platform).
class Noise {
 public:
  explicit Noise(std::uint32_t seed) : state_(seed) {}
  double next(double amplitude) {
    state_ = state_ * 1664525u + 1013904223u;
    return amplitude * (static_cast<double>(state_ >> 8) / static_cast<double>(1u << 24) * 2 - 1);
  }

 private:
  std::uint32_t state_;
};

TEST(Isa, SeaLevelIsZeroFeetAnd69_7KpaIsAbout10000Feet) {
  EXPECT_NEAR(pressure_altitude_ft(101.325), 0.0, 1e-9);
  EXPECT_NEAR(pressure_altitude_ft(69.7), 10'000.0, 20.0);
  // 77.9 kPa, the thesis's cruise cabin, is a cabin altitude of about 7,000 ft.
  EXPECT_NEAR(pressure_altitude_ft(kCruiseCabinKpa), 7'000.0, 100.0);
  EXPECT_NEAR(pressure_at_altitude_kpa(pressure_altitude_ft(55.2)), 55.2, 1e-9);
}

TEST(CabinPressureAggregator, ThirtyAgreeingSeatsGiveTheirMean) {
  CabinPressureAggregator agg;
  Noise noise(1);
  for (int i = 0; i < kSeats; ++i) {
    ASSERT_TRUE(agg.add_reading(seat_name(i), kCruiseCabinKpa + noise.next(0.05), 0));
  }
  const CabinPressureEstimate est = agg.update(100);
  ASSERT_TRUE(est.valid);
  EXPECT_EQ(est.seats_used, 30u);
  EXPECT_EQ(est.seats_rejected, 0u);
  EXPECT_NEAR(est.pressure_kpa, kCruiseCabinKpa, 0.02);
  EXPECT_NEAR(est.altitude_ft, pressure_altitude_ft(est.pressure_kpa), 1e-9);
}

class WithOutliers : public ::testing::TestWithParam<int> {};

TEST_P(WithOutliers, OutliersAmongThirtySeatsAreLeftOut) {
  // A sensor stuck at sea level, one reading low, one slightly but clearly high.
  const std::vector<double> outliers = {101.3, 60.0, 79.5};
  const int n = GetParam();
  CabinPressureAggregator agg;
  Noise noise(2);
  for (int i = 0; i < kSeats; ++i) {
    const double p =
        i < n ? outliers[static_cast<std::size_t>(i)] : kCruiseCabinKpa + noise.next(0.05);
    ASSERT_TRUE(agg.add_reading(seat_name(i), p, 0));
  }
  const CabinPressureEstimate est = agg.update(0);
  ASSERT_TRUE(est.valid);
  EXPECT_EQ(est.seats_rejected, static_cast<std::size_t>(n));
  EXPECT_EQ(est.seats_used, static_cast<std::size_t>(kSeats - n));
  // The plain mean with 101.3 in it would be ~78.7 kPa.
  EXPECT_NEAR(est.pressure_kpa, kCruiseCabinKpa, 0.02);
}

INSTANTIATE_TEST_SUITE_P(OneToThree, WithOutliers, ::testing::Values(1, 2, 3));

TEST(CabinPressureAggregator, ImpossibleReadingsAreDroppedNotTrusted) {
  CabinPressureAggregator agg;
  EXPECT_FALSE(agg.add_reading("1A", std::numeric_limits<double>::quiet_NaN(), 0));
  EXPECT_FALSE(agg.add_reading("1A", std::numeric_limits<double>::infinity(), 0));
  EXPECT_FALSE(agg.add_reading("1A", 5.0, 0));    // below the MPXHZ6130A's 15 kPa
  EXPECT_FALSE(agg.add_reading("1A", 140.0, 0));  // above its 130 kPa
  EXPECT_FALSE(agg.add_reading("", 77.9, 0));
  EXPECT_TRUE(agg.add_reading("1A", 77.9, 10));
  EXPECT_FALSE(agg.add_reading("1A", 77.9, 5));  // older than what it has
}

TEST(CabinPressureAggregator, StaleSeatsAreIgnoredAndTooFewSeatsGiveNoEstimate) {
  CabinPressureAggregator agg;  // stale after 3 s, at least 3 seats
  agg.add_reading("1A", 77.9, 0);
  agg.add_reading("1B", 77.9, 0);
  agg.add_reading("1C", 90.0, 0);
  agg.add_reading("1D", 77.8, 5 * kSecond);
  agg.add_reading("1E", 77.8, 5 * kSecond);
  agg.add_reading("1F", 77.8, 5 * kSecond);
  CabinPressureEstimate est = agg.update(5 * kSecond);
  ASSERT_TRUE(est.valid);
  EXPECT_EQ(est.seats_stale, 3u);
  EXPECT_NEAR(est.pressure_kpa, 77.8, 1e-9);
  est = agg.update(9 * kSecond);  // every reading is stale now
  EXPECT_FALSE(est.valid);
  EXPECT_EQ(est.seats_stale, 6u);
}

TEST(CabinPressureAggregator, DriftingSeatProducesExactlyOneFinding) {
  // Timeline (1 Hz, 10 minutes): seat 2C drifts up by 0.02 kPa/s from t = 60 s, so it is more
  // than 1 kPa off from t = 110 s; 30 s later (t = 140 s) it is reported once, and it stays
  // reported however far it drifts. The cabin estimate is unaffected throughout.
  CabinPressureAggregator agg;
  Noise noise(3);
  const std::string drifter = "2C";
  std::vector<DriftFinding> findings;
  for (TimeMs t = 0; t <= 600 * kSecond; t += kSecond) {
    for (int i = 0; i < kSeats; ++i) {
      double p = kCruiseCabinKpa + noise.next(0.05);
      if (seat_name(i) == drifter && t > 60 * kSecond) {
        p += 0.02 * static_cast<double>(t - 60 * kSecond) / kSecond;
      }
      agg.add_reading(seat_name(i), p, t);
    }
    const CabinPressureEstimate est = agg.update(t);
    ASSERT_TRUE(est.valid);
    ASSERT_NEAR(est.pressure_kpa, kCruiseCabinKpa, 0.03) << "t = " << t;
    for (DriftFinding& f : agg.take_findings()) findings.push_back(f);
    if (t == 139 * kSecond) {
      EXPECT_TRUE(findings.empty());
    }
  }
  ASSERT_EQ(findings.size(), 1u);
  EXPECT_EQ(findings[0].seat_id, drifter);
  EXPECT_NEAR(static_cast<double>(findings[0].since_ms), 110.0 * kSecond, 2.0 * kSecond);
  EXPECT_NEAR(static_cast<double>(findings[0].reported_ms), 140.0 * kSecond, 2.0 * kSecond);
  EXPECT_GT(findings[0].offset_kpa, 1.0);
  EXPECT_EQ(agg.drifting_seats(), std::vector<std::string>{drifter});
}

TEST(CabinPressureAggregator, SeatOffOnlyNowAndThenIsNotAFinding) {
  // 1B reads 1.5 kPa high for 20 s out of every 40 s: never 30 s in a row.
  CabinPressureAggregator agg;
  for (TimeMs t = 0; t <= 600 * kSecond; t += kSecond) {
    for (int i = 0; i < kSeats; ++i) {
      const bool off = seat_name(i) == "1B" && (t / kSecond) % 40 < 20;
      agg.add_reading(seat_name(i), kCruiseCabinKpa + (off ? 1.5 : 0.0), t);
    }
    agg.update(t);
  }
  EXPECT_TRUE(agg.take_findings().empty());
}

TEST(CabinPressureAggregator, SeatBackInLineEndsTheEpisodeAndMayBeReportedAgain) {
  CabinPressureAggregator agg;
  auto run = [&](TimeMs from, TimeMs to, double offset) {
    for (TimeMs t = from; t < to; t += kSecond) {
      for (int i = 0; i < kSeats; ++i) {
        agg.add_reading(seat_name(i), kCruiseCabinKpa + (i == 0 ? offset : 0.0), t);
      }
      agg.update(t);
    }
  };
  run(0, 40 * kSecond, 2.0);  // off 40 s: one finding
  EXPECT_EQ(agg.take_findings().size(), 1u);
  run(40 * kSecond, 60 * kSecond, 0.0);  // recalibrated
  EXPECT_TRUE(agg.drifting_seats().empty());
  run(60 * kSecond, 100 * kSecond, -2.0);  // off again
  EXPECT_EQ(agg.take_findings().size(), 1u);
}

// Feeds an altitude profile at 1 Hz; returns the time it latched, or -1.
template <typename Profile>
TimeMs run_detector(DepressurizationDetector& det, TimeMs from, TimeMs to, Profile altitude_at) {
  for (TimeMs t = from; t <= to; t += kSecond) {
    if (det.update(altitude_at(t), t).latched) return t;
  }
  return -1;
}

TEST(DepressurizationDetector, NormalCabinClimbWithNoiseDoesNotLatch) {
  // Cabin climbs from 0 to 7,000 ft in 20 minutes (350 ft/min), then cruises, noise +-100 ft.
  DepressurizationDetector det;
  Noise noise(4);
  const TimeMs latched = run_detector(det, 0, 3600 * kSecond, [&](TimeMs t) {
    const double minutes = static_cast<double>(t) / 60'000.0;
    return std::min(350.0 * minutes, 7000.0) + noise.next(100.0);
  });
  EXPECT_EQ(latched, -1);
  EXPECT_FALSE(det.state().latched);
}

TEST(DepressurizationDetector, OneGlitchedEstimateDoesNotLatch) {
  DepressurizationDetector det;
  const TimeMs latched = run_detector(det, 0, 120 * kSecond, [](TimeMs t) {
    return t == 60 * kSecond ? 10'500.0 : 7'000.0;  // one estimate above the limit
  });
  EXPECT_EQ(latched, -1);
}

TEST(DepressurizationDetector, SlowLeakLatchesByLevelTwoSecondsAfterCrossing10000Feet) {
  // 7,000 ft climbing 600 ft/min: below the rate limit; exactly 10,000 ft at t = 300 s, above it
  // from 301 s, latched once it has been above for 2 s.
  DepressurizationDetector det;
  const TimeMs latched = run_detector(det, 0, 600 * kSecond, [](TimeMs t) {
    return 7000.0 + 600.0 * static_cast<double>(t) / 60'000.0;
  });
  EXPECT_EQ(latched, 303 * kSecond);
  EXPECT_EQ(det.state().cause, DepressurizationCause::kLevel);
}

TEST(DepressurizationDetector, RapidDecompressionLatchesByRateBeforeTheLevel) {
  // Cruise at 7,000 ft, then from t = 60 s the cabin climbs 8,000 ft/min.
  DepressurizationDetector det;
  const TimeMs latched = run_detector(det, 0, 200 * kSecond, [](TimeMs t) {
    const double climbing_min = static_cast<double>(std::max<TimeMs>(0, t - 60 * kSecond)) / 60e3;
    return 7000.0 + 8000.0 * climbing_min;
  });
  ASSERT_GT(latched, 60 * kSecond);
  EXPECT_LE(latched, 70 * kSecond);
  EXPECT_EQ(det.state().cause, DepressurizationCause::kRate);
  EXPECT_LT(det.state().altitude_ft, 10'000.0);
  EXPECT_GT(det.state().climb_rate_fpm, 2000.0);
}

TEST(DepressurizationDetector, LatchHoldsUntilResetAndResetWaitsForTheLevel) {
  DepressurizationDetector det;
  TimeMs t = 0;
  for (; t <= 5 * kSecond; t += kSecond) det.update(12'000.0, t);
  ASSERT_TRUE(det.state().latched);
  EXPECT_FALSE(det.reset(t).ok);  // still above 10,000 ft
  for (; t <= 60 * kSecond; t += kSecond) det.update(8'000.0, t);
  EXPECT_TRUE(det.state().latched);  // back below: still latched
  EXPECT_TRUE(det.reset(t).ok);
  EXPECT_FALSE(det.state().latched);
  for (; t <= 120 * kSecond; t += kSecond) det.update(8'000.0, t);
  EXPECT_FALSE(det.state().latched);
}

TEST(DepressurizationDetector, LevelLimitIsConfigurable) {
  DepressurizationConfig config;
  config.level_limit_ft = 8'000.0;
  DepressurizationDetector det(config);
  for (TimeMs t = 0; t <= 5 * kSecond; t += kSecond) det.update(8'500.0, t);
  EXPECT_TRUE(det.state().latched);
}

}  // namespace
}  // namespace cabin_hub
