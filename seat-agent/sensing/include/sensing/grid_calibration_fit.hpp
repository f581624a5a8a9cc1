// Fitting a GridCalibration from grids of raw counts, each taken under one known uniform load,
// and choosing the method by leave-one-load-out cross-validation (docs/sensing.md "Calibrating
// any grid mat"). Pure: the grids come in as values (recording/calibration_grids.hpp reads them).
//
//   seat_agent::GridCalibrationData data{28, 56, {{0.0, counts0, "a.csv"}, {0.5, counts1, ...}}};
//   seat_agent::GridFitOptions options;  options.saturation_counts = 206;
//   seat_agent::CrossValidation cv = seat_agent::cross_validate(data, kAllGridMethods, options);
//   seat_agent::GridCalibration cal = seat_agent::fit_grid_calibration(data, cv.best, options);
#pragma once

#include <array>
#include <span>
#include <string>
#include <vector>

#include "sensing/grid_calibration.hpp"

namespace seat_agent {

struct CalibrationGrid {
  double load = 0;             // the known uniform load, in GridFitOptions::unit
  std::vector<double> counts;  // rows x cols, row-major, row 0 = the first line of the file
  std::string source;          // file name, for errors
};

struct GridCalibrationData {
  int rows = 0, cols = 0;
  std::vector<CalibrationGrid> grids;  // one per file; several may share a load
};

struct GridFitOptions {
  std::string unit = "kPa";
  double saturation_counts = 255;  // counts at or above it are saturated, kept out of the fits
  // A cell whose unsaturated counts span less than this over the loads does not respond (flat).
  double flat_span_counts = 2;
};

inline constexpr std::array<GridCalibrationMethod, 3> kAllGridMethods = {
    GridCalibrationMethod::kMonotone, GridCalibrationMethod::kPowerShrunk,
    GridCalibrationMethod::kExponential};

// Throws GridCalibrationError naming the grid's source when the data cannot be fitted: sizes that
// differ from rows x cols, a load that is negative or not finite, fewer than min_loads distinct
// loads.
void check_calibration_data(const GridCalibrationData& data, std::size_t min_loads);

// Fits every cell by one method; needs >= 2 distinct loads. The result is prepared.
GridCalibration fit_grid_calibration(const GridCalibrationData& data, GridCalibrationMethod method,
                                     const GridFitOptions& options);

struct MethodScore {
  GridCalibrationMethod method{};
  double median_relative_error = 0;  // |load read - load| / load over held-out cells and loads
  double p95_relative_error = 0;
  std::size_t samples = 0;  // held-out (cell, file) pairs scored
};

struct CrossValidation {
  std::vector<MethodScore> scores;  // in the order the methods were given
  GridCalibrationMethod best{};     // lowest median error; the lower p95 breaks a tie
  std::size_t folds = 0;            // loads held out
};

// Leave-one-load-out: each interior load (not the smallest nor the largest, so no fold asks a
// method to extrapolate) is held out in turn, every method is fitted on the other files, and the
// held-out files are read through it. Cells saturated or flat in a fold are not scored (the reader
// flags them). Needs >= 3 distinct loads.
CrossValidation cross_validate(const GridCalibrationData& data,
                               std::span<const GridCalibrationMethod> methods,
                               const GridFitOptions& options);

}  // namespace seat_agent
