#include "sensing/grid_calibration.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sensing/pchip.hpp"

namespace seat_agent {

std::string_view to_string(GridCalibrationMethod method) {
  switch (method) {
    case GridCalibrationMethod::kMonotone:
      return "monotone";
    case GridCalibrationMethod::kPowerShrunk:
      return "power";
    case GridCalibrationMethod::kExponential:
      return "exponential";
  }
  return "monotone";
}

std::optional<GridCalibrationMethod> parse_grid_calibration_method(std::string_view text) {
  if (text == "monotone") return GridCalibrationMethod::kMonotone;
  if (text == "power") return GridCalibrationMethod::kPowerShrunk;
  if (text == "exponential") return GridCalibrationMethod::kExponential;
  return std::nullopt;
}

double GridCalibration::load_at(std::size_t cell, double count, std::uint8_t& flags) const {
  const CellCalibration& c = cells[cell];
  flags = 0;
  if (!c.calibrated) {
    flags = kCellUncalibrated;
    return std::numeric_limits<double>::quiet_NaN();
  }
  if (!std::isfinite(count)) {
    flags = kCellNoReading;
    return std::numeric_limits<double>::quiet_NaN();
  }
  double x = count;
  if (count >= saturation_counts) {
    flags |= kCellSaturated;
    x = c.count_max;
  } else if (count > c.count_max) {
    flags |= kCellAboveRange;
    x = c.count_max;
  } else if (count < c.count_min) {
    // With a zero load among the calibration loads, a count below the cell's lowest is an empty
    // cell reading low: 0 load, nothing to flag.
    if (load_min > 0) flags |= kCellBelowRange;
    x = c.count_min;
  }
  double load = 0;
  switch (method) {
    case GridCalibrationMethod::kMonotone:
      load = pchip_eval(c.knot_counts, c.knot_loads, c.knot_slopes, x);
      break;
    case GridCalibrationMethod::kPowerShrunk: {
      const double g = x / (full_scale_counts - x);
      load = g > 0 ? c.a * std::pow(g, c.b) : 0.0;
      break;
    }
    case GridCalibrationMethod::kExponential:
      load = c.a * std::exp(c.b * x) + c.c;
      break;
  }
  if (load > load_max) {
    if (!(flags & kCellSaturated)) flags |= kCellAboveRange;
    load = load_max;
  } else if (load < load_min) {
    if (load_min > 0) flags |= kCellBelowRange;
    load = load_min;
  }
  return load;
}

void GridCalibration::prepare() {
  if (method != GridCalibrationMethod::kMonotone) return;
  for (CellCalibration& c : cells) {
    c.knot_slopes.assign(c.knot_counts.size(), 0.0);
    if (c.calibrated) pchip_slopes(c.knot_counts, c.knot_loads, c.knot_slopes);
  }
}

void GridCalibration::validate(const std::string& origin) const {
  auto fail = [&](const std::string& what) { throw GridCalibrationError(origin + ": " + what); };
  if (rows <= 0 || cols <= 0) fail("rows and cols must be > 0");
  if (cells.size() != static_cast<std::size_t>(rows) * static_cast<std::size_t>(cols)) {
    fail("has " + std::to_string(cells.size()) + " cells, rows x cols is " +
         std::to_string(rows * cols));
  }
  if (!(std::isfinite(load_min) && std::isfinite(load_max) && load_min >= 0 &&
        load_min < load_max)) {
    fail("calibrated range must be 0 <= min < max");
  }
  if (!(saturation_counts > 0)) fail("saturation_counts must be > 0");
  if (method == GridCalibrationMethod::kPowerShrunk && !(full_scale_counts > saturation_counts)) {
    fail("full_scale_counts must exceed saturation_counts");
  }
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const CellCalibration& c = cells[k];
    if (!c.calibrated) continue;
    const std::string where = "cell " + std::to_string(k / static_cast<std::size_t>(cols)) + "," +
                              std::to_string(k % static_cast<std::size_t>(cols)) + ": ";
    if (!(std::isfinite(c.count_min) && std::isfinite(c.count_max) && c.count_min <= c.count_max)) {
      fail(where + "count range must be finite, min <= max");
    }
    if (method == GridCalibrationMethod::kMonotone) {
      if (c.knot_counts.empty() || c.knot_counts.size() != c.knot_loads.size()) {
        fail(where + "needs as many knot loads as knot counts (>= 1)");
      }
      for (std::size_t i = 0; i < c.knot_counts.size(); ++i) {
        if (!std::isfinite(c.knot_counts[i]) || !std::isfinite(c.knot_loads[i])) {
          fail(where + "knots must be finite");
        }
        if (i > 0 &&
            !(c.knot_counts[i] > c.knot_counts[i - 1] && c.knot_loads[i] >= c.knot_loads[i - 1])) {
          fail(where + "knots must rise: counts strictly, loads not fall");
        }
      }
    } else if (!(std::isfinite(c.a) && std::isfinite(c.b) && std::isfinite(c.c))) {
      fail(where + "parameters must be finite");
    }
  }
}

void apply_grid_calibration(const GridCalibration& calibration, std::span<const double> counts,
                            CalibratedGrid& out) {
  const std::size_t n = calibration.cell_count();
  out.load.resize(n);
  out.flags.resize(n);
  out.saturated = out.below_range = out.above_range = out.uncalibrated = out.no_reading = 0;
  for (std::size_t k = 0; k < n; ++k) {
    const double count = k < counts.size() ? counts[k] : std::numeric_limits<double>::quiet_NaN();
    out.load[k] = calibration.load_at(k, count, out.flags[k]);
    const std::uint8_t f = out.flags[k];
    out.saturated += (f & kCellSaturated) != 0;
    out.below_range += (f & kCellBelowRange) != 0;
    out.above_range += (f & kCellAboveRange) != 0;
    out.uncalibrated += (f & kCellUncalibrated) != 0;
    out.no_reading += (f & kCellNoReading) != 0;
  }
}

}  // namespace seat_agent
