#include "sensing/grid_calibration_fit.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "grid_cell_fits.hpp"

namespace seat_agent {
namespace {

using grid_fit::CellPoint;

// The divider's ceiling sits one count above saturation, so g stays finite on every fitted point.
constexpr double kFullScaleAboveSaturation = 1;

std::vector<std::vector<CellPoint>> cell_points(const GridCalibrationData& data,
                                                const GridFitOptions& options) {
  const std::size_t cells = static_cast<std::size_t>(data.rows) * data.cols;
  std::vector<std::vector<CellPoint>> points(cells);
  for (const CalibrationGrid& grid : data.grids) {
    for (std::size_t k = 0; k < cells; ++k) {
      const double count = grid.counts[k];
      if (std::isfinite(count) && count < options.saturation_counts) {
        points[k].push_back({count, grid.load});
      }
    }
  }
  return points;
}

// A cell responds when its unsaturated points cover two loads and their counts move.
bool responds(const std::vector<CellPoint>& points, const GridFitOptions& options) {
  if (points.empty()) return false;
  double lo = points[0].count, hi = points[0].count;
  std::set<double> loads;
  for (const CellPoint& p : points) {
    lo = std::min(lo, p.count), hi = std::max(hi, p.count);
    loads.insert(p.load);
  }
  return loads.size() >= 2 && hi - lo >= options.flat_span_counts;
}

}  // namespace

void check_calibration_data(const GridCalibrationData& data, std::size_t min_loads) {
  if (data.rows <= 0 || data.cols <= 0) {
    throw GridCalibrationError("calibration grids need rows and cols > 0");
  }
  const std::size_t cells = static_cast<std::size_t>(data.rows) * data.cols;
  std::set<double> loads;
  for (const CalibrationGrid& grid : data.grids) {
    if (grid.counts.size() != cells) {
      throw GridCalibrationError(grid.source + ": has " + std::to_string(grid.counts.size()) +
                                 " cells, the mat has " + std::to_string(cells));
    }
    if (!std::isfinite(grid.load) || grid.load < 0) {
      throw GridCalibrationError(grid.source + ": load must be finite and >= 0");
    }
    loads.insert(grid.load);
  }
  if (loads.size() < min_loads) {
    std::string names;
    for (const CalibrationGrid& grid : data.grids) {
      names += (names.empty() ? "" : ", ") + grid.source;
    }
    throw GridCalibrationError("too few loads: " + std::to_string(loads.size()) + " distinct in " +
                               (names.empty() ? "no files" : names) + "; need at least " +
                               std::to_string(min_loads));
  }
}

GridCalibration fit_grid_calibration(const GridCalibrationData& data, GridCalibrationMethod method,
                                     const GridFitOptions& options) {
  check_calibration_data(data, 2);
  GridCalibration cal;
  cal.rows = data.rows;
  cal.cols = data.cols;
  cal.unit = options.unit;
  cal.method = method;
  cal.saturation_counts = options.saturation_counts;
  cal.full_scale_counts = options.saturation_counts + kFullScaleAboveSaturation;
  cal.load_min = cal.load_max = data.grids[0].load;
  for (const CalibrationGrid& grid : data.grids) {
    cal.load_min = std::min(cal.load_min, grid.load);
    cal.load_max = std::max(cal.load_max, grid.load);
  }
  const auto points = cell_points(data, options);
  cal.cells.resize(points.size());
  std::vector<bool> live(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) live[k] = responds(points[k], options);

  grid_fit::PowerPrior prior;
  if (method == GridCalibrationMethod::kPowerShrunk) {
    double u_sum = 0, u_n = 0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (!live[k]) continue;
      for (const CellPoint& p : points[k]) {
        if (p.load > 0 && p.count > 0) {
          u_sum += grid_fit::power_log_ratio(p.count, cal.full_scale_counts), u_n += 1;
        }
      }
    }
    const double u0 = u_n > 0 ? u_sum / u_n : 0;
    std::vector<grid_fit::PowerOls> own;
    for (std::size_t k = 0; k < points.size(); ++k) {
      if (live[k]) own.push_back(grid_fit::ols_power_cell(points[k], cal.full_scale_counts, u0));
    }
    prior = grid_fit::estimate_power_prior(own, cal.full_scale_counts, u0);
  }
  for (std::size_t k = 0; k < points.size(); ++k) {
    if (!live[k]) continue;
    switch (method) {
      case GridCalibrationMethod::kMonotone:
        cal.cells[k] = grid_fit::fit_monotone_cell(points[k]);
        break;
      case GridCalibrationMethod::kPowerShrunk:
        cal.cells[k] = grid_fit::fit_power_cell(points[k], prior);
        break;
      case GridCalibrationMethod::kExponential:
        cal.cells[k] = grid_fit::fit_exponential_cell(points[k]);
        break;
    }
  }
  cal.prepare();
  return cal;
}

}  // namespace seat_agent
