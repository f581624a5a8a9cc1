// Reads the grids of a grid-mat calibration (docs/sensing.md "Calibrating any grid mat"): CSV
// grids of raw counts, one known uniform load per file, given in file order or taken from each
// file's name. The thin file side of sensing/grid_calibration_fit.hpp.
//
//   seat_agent::CalibrationGridOptions o;
//   o.loads_from_name = "_([0-9.]+)pa";       // first capture group: the load
//   seat_agent::GridCalibrationData data = seat_agent::read_calibration_grids(files, o);
//
// Errors are GridCalibrationError naming the file, and the line where there is one:
// "b.csv:28: grid is 27 x 56, the first file's is 28 x 56", "c.csv:3: field 7 ('x') is not a
// number", "d.csv: no load: --loads gives 3 loads for 4 files".
#pragma once

#include <string>
#include <vector>

#include "recording/csv_grid.hpp"
#include "sensing/grid_calibration_fit.hpp"

namespace seat_agent {

struct CalibrationGridOptions {
  // Layout, rows, cols. Units and scale are ignored: calibration reads raw counts. The grid is
  // kept in the files' order (row 0 = the first line), whatever bottom_first says.
  CsvOptions csv;
  std::vector<double> loads;    // one per file, in file order; or
  std::string loads_from_name;  // a regular expression (ECMAScript) searched in the file name
  double load_scale = 1.0;      // every load is multiplied by it (a unit conversion)
};

// One grid per file; a file of the frame-per-line layout gives the mean of its frames.
GridCalibrationData read_calibration_grids(const std::vector<std::string>& paths,
                                           const CalibrationGridOptions& options);

// The load a file name carries under `pattern` (its first capture group); throws naming the file.
double load_from_file_name(const std::string& path, const std::string& pattern);

}  // namespace seat_agent
