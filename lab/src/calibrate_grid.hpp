// seat-lab calibrate on CSV grids of raw counts (any grid mat): reads one grid per known uniform
// load, cross-validates the fitting methods (leave one load out), fits the chosen one per cell
// and writes a grid-calibration file (docs/sensing.md "Calibrating any grid mat").
//
//   seat-lab calibrate grids/*.csv --loads-from-name '_([0-9.]+)pa' --unit kPa --out cal.json
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace lab {

struct GridCalibrateOptions {
  std::string layout = "matrix";  // CSV: matrix (one grid per file) | line (frames, averaged)
  std::string columns;            // line layout: fields A:B
  int rows = 0, cols = 0;
  std::string loads_from_name;  // regex; its first capture group is the file's load
  double load_scale = 1.0;
  std::string unit = "kPa";
  std::string method = "auto";   // auto | monotone | power | exponential
  double saturation_counts = 0;  // 0: the ADC's top count, 2^bits - 1 for the largest count read
  double flat_span_counts = 2;
};

// Adds the CSV-only options to the calibrate command.
void add_grid_calibrate_options(CLI::App& command, GridCalibrateOptions& options);

// loads: --loads in file order (may be empty). Returns the exit status.
int run_calibrate_grid(const std::vector<std::string>& files, const std::vector<double>& loads,
                       const GridCalibrateOptions& options, const std::string& out, bool json);

}  // namespace lab
