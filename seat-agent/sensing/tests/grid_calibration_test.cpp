// Grid-mat calibration on synthetic mats whose per-cell curves are known: recovery within the
// noise, the cross-validation's choice on data made to favour each method, the exponential fit
// reimplemented, and clamping with flags outside what was calibrated.
#include "sensing/grid_calibration.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <random>

#include "sensing/grid_calibration_fit.hpp"

using namespace seat_agent;

namespace {

constexpr int kRows = 6, kCols = 8;
constexpr double kSaturationCounts = 255, kFullScale = 256;

// One cell's true curve, count as a function of load.
using TrueCurve = std::function<double(std::size_t cell, double load_kpa)>;

// Power law in the divider ratio, load = a g^b, g = count / (S - count); a and b vary by cell.
struct PowerMat {
  std::vector<double> a, b;
  explicit PowerMat(unsigned seed) {
    std::mt19937 rng(seed);
    std::normal_distribution<double> z(0, 1);
    for (int k = 0; k < kRows * kCols; ++k) {
      a.push_back(2.0 * std::exp(0.25 * z(rng)));
      b.push_back(1.5 * std::exp(0.1 * z(rng)));
    }
  }
  double count(std::size_t cell, double load) const {
    const double g = std::pow(load / a[cell], 1 / b[cell]);
    return kFullScale * g / (1 + g);
  }
  // The relative load error one count of noise makes at this count: b S / (count (S - count)).
  double relative_error_per_count(std::size_t cell, double count) const {
    return b[cell] * kFullScale / (count * (kFullScale - count));
  }
};

GridCalibrationData make_data(const TrueCurve& curve, const std::vector<double>& loads,
                              double noise_counts, unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0, noise_counts);
  GridCalibrationData data{kRows, kCols, {}};
  for (const double load : loads) {
    CalibrationGrid grid{load, {}, "load " + std::to_string(load)};
    for (std::size_t k = 0; k < static_cast<std::size_t>(kRows * kCols); ++k) {
      const double c = std::round(curve(k, load) + (noise_counts > 0 ? noise(rng) : 0.0));
      grid.counts.push_back(std::clamp(c, 0.0, kSaturationCounts));
    }
    data.grids.push_back(std::move(grid));
  }
  return data;
}

std::vector<double> geometric_loads(double lo, double hi, int n) {
  std::vector<double> loads;
  for (int i = 0; i < n; ++i) loads.push_back(lo * std::pow(hi / lo, i / (n - 1.0)));
  return loads;
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

GridFitOptions options() {
  GridFitOptions o;
  o.saturation_counts = kSaturationCounts;
  return o;
}

const MethodScore& score_of(const CrossValidation& cv, GridCalibrationMethod m) {
  return *std::find_if(cv.scores.begin(), cv.scores.end(),
                       [&](const MethodScore& s) { return s.method == m; });
}

}  // namespace

TEST(GridCalibration, ShrunkPowerLawRecoversANoisyMatWithinItsNoise) {
  const PowerMat truth(1);
  const auto curve = [&](std::size_t k, double load) { return truth.count(k, load); };
  const double noise_counts = 1.0;
  const GridCalibrationData data = make_data(curve, geometric_loads(0.5, 8, 12), noise_counts, 2);
  for (const auto method :
       {GridCalibrationMethod::kPowerShrunk, GridCalibrationMethod::kMonotone}) {
    const GridCalibration cal = fit_grid_calibration(data, method, options());
    std::vector<double> error, noise;
    for (const double load : {0.7, 1.3, 2.9, 5.5}) {
      for (std::size_t k = 0; k < cal.cell_count(); ++k) {
        const double count = truth.count(k, load);  // noise-free: the curve itself is judged
        std::uint8_t flags = 0;
        error.push_back(std::abs(cal.load_at(k, count, flags) - load) / load);
        EXPECT_EQ(flags, 0) << "cell " << k << " load " << load;
        noise.push_back(truth.relative_error_per_count(k, count) * noise_counts);
      }
    }
    // One noisy reading misses by about `noise`; a fit over 12 of them should do better than
    // one reading (the power law) or about as well (interpolating the noisy knots).
    const double factor = method == GridCalibrationMethod::kPowerShrunk ? 1.0 : 1.5;
    EXPECT_LT(quantile(error, 0.5), factor * quantile(noise, 0.5)) << to_string(method);
    EXPECT_LT(quantile(error, 0.95), 3 * factor * quantile(noise, 0.95)) << to_string(method);
  }
}

TEST(GridCalibration, CrossValidationPicksThePowerLawOnFewNoisyLoadsOfAPowerLawMat) {
  const PowerMat truth(3);
  const auto curve = [&](std::size_t k, double load) { return truth.count(k, load); };
  const GridCalibrationData data = make_data(curve, {0.5, 1, 2, 4, 8}, 4.0, 4);
  const CrossValidation cv = cross_validate(data, kAllGridMethods, options());
  EXPECT_EQ(cv.folds, 3u);
  EXPECT_EQ(cv.best, GridCalibrationMethod::kPowerShrunk);
  EXPECT_LT(score_of(cv, GridCalibrationMethod::kPowerShrunk).median_relative_error,
            score_of(cv, GridCalibrationMethod::kMonotone).median_relative_error);
  EXPECT_EQ(score_of(cv, GridCalibrationMethod::kMonotone).samples, 3u * kRows * kCols);
}

TEST(GridCalibration, CrossValidationPicksMonotoneOnManyCleanLoadsOfAKinkedCurve) {
  // Count rises 10 per kPa up to 4 kPa, then 30 per kPa: no power or exponential law has the
  // kink, interpolation through 20 clean loads does.
  const auto curve = [](std::size_t k, double load) {
    const double offset = 20.0 + static_cast<double>(k % 7) * 3;
    return offset + (load <= 4 ? 10 * load : 40 + 30 * (load - 4));
  };
  std::vector<double> loads;
  for (int i = 1; i <= 20; ++i) loads.push_back(0.4 * i);
  const CrossValidation cv =
      cross_validate(make_data(curve, loads, 0.0, 5), kAllGridMethods, options());
  EXPECT_EQ(cv.best, GridCalibrationMethod::kMonotone);
  EXPECT_LT(score_of(cv, GridCalibrationMethod::kMonotone).p95_relative_error,
            score_of(cv, GridCalibrationMethod::kPowerShrunk).p95_relative_error);
}

TEST(GridCalibration, ExponentialFitRecoversTheWillowecLawOnExactData) {
  // load = a exp(b count) + c inverted for the counts: a = 0.002, b = 0.03, c = 0.1.
  const auto curve = [](std::size_t k, double load) {
    const double a = 0.002 * (1 + 0.01 * static_cast<double>(k % 5));
    return std::log((load - 0.1) / a) / 0.03;
  };
  const GridCalibration cal =
      fit_grid_calibration(make_data(curve, geometric_loads(0.2, 2.5, 10), 0.0, 6),
                           GridCalibrationMethod::kExponential, options());
  // Counts are rounded to whole counts, so the parameters come back to a few per cent.
  const CellCalibration& cell = cal.cells[0];
  EXPECT_NEAR(cell.b, 0.03, 0.03 * 0.05);
  EXPECT_NEAR(cell.c, 0.1, 0.02);
  EXPECT_NEAR(cell.a, 0.002, 0.002 * 0.3);
}

TEST(GridCalibration, SaturatedAndOutOfRangeCountsAreClampedAndFlagged) {
  const PowerMat truth(7);
  auto curve = [&](std::size_t k, double load) {
    return k == 5 ? 100.0 : truth.count(k, load);  // cell 5 does not respond
  };
  const GridCalibrationData data = make_data(curve, geometric_loads(1, 6, 6), 0.0, 8);
  for (const auto method : kAllGridMethods) {
    const GridCalibration cal = fit_grid_calibration(data, method, options());
    const CellCalibration& cell = cal.cells[0];
    std::vector<double> counts(cal.cell_count(), truth.count(0, 2.0));
    counts[0] = kSaturationCounts;            // at the ADC's top
    counts[1] = cal.cells[1].count_max + 10;  // above what cell 1 was calibrated on
    counts[2] = cal.cells[2].count_min - 10;  // below, and the range does not reach 0 load
    counts[3] = std::nan("");
    CalibratedGrid out;
    apply_grid_calibration(cal, counts, out);
    SCOPED_TRACE(std::string(to_string(method)));
    EXPECT_TRUE(out.flags[0] & kCellSaturated);
    EXPECT_LE(out.load[0], cal.load_max);
    std::uint8_t flags = 0;
    EXPECT_DOUBLE_EQ(out.load[0], cal.load_at(0, cell.count_max, flags));
    EXPECT_TRUE(out.flags[1] & kCellAboveRange);
    EXPECT_LE(out.load[1], cal.load_max);
    EXPECT_TRUE(out.flags[2] & kCellBelowRange);
    EXPECT_GE(out.load[2], cal.load_min);
    EXPECT_TRUE(out.flags[3] & kCellNoReading);
    EXPECT_TRUE(out.flags[5] & kCellUncalibrated);
    EXPECT_TRUE(std::isnan(out.load[5]));
    EXPECT_EQ(out.saturated, 1);
    EXPECT_GE(out.above_range, 1);
    EXPECT_GE(out.below_range, 1);
    EXPECT_EQ(out.uncalibrated, 1);
    EXPECT_EQ(out.flags[4], 0);  // an ordinary reading
  }
}

TEST(GridCalibration, ZeroLoadAmongTheLoadsMeansLowCountsReadZeroUnflagged) {
  const PowerMat truth(9);
  auto curve = [&](std::size_t k, double load) { return load == 0 ? 10.0 : truth.count(k, load); };
  std::vector<double> loads{0.0};
  for (double l : geometric_loads(0.5, 8, 6)) loads.push_back(l);
  const GridCalibration cal = fit_grid_calibration(make_data(curve, loads, 0.0, 10),
                                                   GridCalibrationMethod::kMonotone, options());
  std::uint8_t flags = 0;
  EXPECT_DOUBLE_EQ(cal.load_at(0, 3.0, flags), 0.0);
  EXPECT_EQ(flags, 0);
}

TEST(GridCalibration, TooFewLoadsOrAWrongSizedGridNameTheFiles) {
  const PowerMat truth(11);
  const auto curve = [&](std::size_t k, double load) { return truth.count(k, load); };
  GridCalibrationData data = make_data(curve, {1, 2}, 0.0, 12);
  data.grids[0].source = "one.csv";
  data.grids[1].source = "two.csv";
  try {
    (void)cross_validate(data, kAllGridMethods, options());
    FAIL() << "two loads cross-validated";
  } catch (const GridCalibrationError& e) {
    EXPECT_NE(std::string(e.what()).find("too few loads"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("two.csv"), std::string::npos) << e.what();
  }
  data.grids[1].counts.pop_back();
  EXPECT_THROW(
      {
        try {
          (void)fit_grid_calibration(data, GridCalibrationMethod::kMonotone, options());
        } catch (const GridCalibrationError& e) {
          EXPECT_EQ(std::string(e.what()).rfind("two.csv: has 47 cells", 0), 0u) << e.what();
          throw;
        }
      },
      GridCalibrationError);
}
