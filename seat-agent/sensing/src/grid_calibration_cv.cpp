#include <algorithm>
#include <cmath>
#include <set>

#include "sensing/grid_calibration_fit.hpp"

namespace seat_agent {
namespace {

// Linear interpolation between order statistics (numpy's default percentile).
double quantile(std::vector<double>& sorted_values, double q) {
  if (sorted_values.empty()) return std::nan("");
  const double at = q * static_cast<double>(sorted_values.size() - 1);
  const std::size_t lo = static_cast<std::size_t>(std::floor(at));
  const std::size_t hi = std::min(lo + 1, sorted_values.size() - 1);
  return sorted_values[lo] +
         (at - static_cast<double>(lo)) * (sorted_values[hi] - sorted_values[lo]);
}

}  // namespace

CrossValidation cross_validate(const GridCalibrationData& data,
                               std::span<const GridCalibrationMethod> methods,
                               const GridFitOptions& options) {
  check_calibration_data(data, 3);
  std::set<double> loads;
  for (const CalibrationGrid& grid : data.grids) loads.insert(grid.load);
  const std::vector<double> interior(std::next(loads.begin()), std::prev(loads.end()));
  std::vector<std::vector<double>> errors(methods.size());
  for (const double held_load : interior) {
    GridCalibrationData train{data.rows, data.cols, {}};
    std::vector<const CalibrationGrid*> held;
    for (const CalibrationGrid& grid : data.grids) {
      if (grid.load == held_load) {
        held.push_back(&grid);
      } else {
        train.grids.push_back(grid);
      }
    }
    for (std::size_t m = 0; m < methods.size(); ++m) {
      const GridCalibration cal = fit_grid_calibration(train, methods[m], options);
      for (const CalibrationGrid* grid : held) {
        for (std::size_t k = 0; k < cal.cell_count(); ++k) {
          const double count = grid->counts[k];
          if (!cal.cells[k].calibrated || !std::isfinite(count) ||
              count >= options.saturation_counts) {
            continue;
          }
          std::uint8_t flags = 0;
          const double load = cal.load_at(k, count, flags);
          errors[m].push_back(std::abs(load - held_load) / held_load);
        }
      }
    }
  }
  CrossValidation cv;
  cv.folds = interior.size();
  for (std::size_t m = 0; m < methods.size(); ++m) {
    std::sort(errors[m].begin(), errors[m].end());
    cv.scores.push_back(
        {methods[m], quantile(errors[m], 0.5), quantile(errors[m], 0.95), errors[m].size()});
  }
  const auto best = std::min_element(cv.scores.begin(), cv.scores.end(),
                                     [](const MethodScore& x, const MethodScore& y) {
                                       return x.median_relative_error < y.median_relative_error ||
                                              (x.median_relative_error == y.median_relative_error &&
                                               x.p95_relative_error < y.p95_relative_error);
                                     });
  if (best != cv.scores.end()) cv.best = best->method;
  return cv;
}

}  // namespace seat_agent
