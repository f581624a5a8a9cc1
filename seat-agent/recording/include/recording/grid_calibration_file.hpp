// The grid-calibration file (docs/sensing.md "Calibrating any grid mat"): a GridCalibration as
// versioned JSON, with the cross-validation that chose its method when there was one.
//
//   seat_agent::save_grid_calibration_file("cal.json", calibration, &cv);
//   seat_agent::GridCalibration cal = seat_agent::load_grid_calibration_file("cal.json");
//
// Errors are GridCalibrationError: "cal.json: cells[12]: field 'knots' has the wrong type ...".
#pragma once

#include <string>
#include <string_view>

#include "sensing/grid_calibration.hpp"
#include "sensing/grid_calibration_fit.hpp"

namespace seat_agent {

std::string grid_calibration_to_json_text(const GridCalibration& calibration,
                                          const CrossValidation* cv = nullptr);
// Parsed, validated and prepared.
GridCalibration grid_calibration_from_json_text(std::string_view text, const std::string& origin);

GridCalibration load_grid_calibration_file(const std::string& path);
void save_grid_calibration_file(const std::string& path, const GridCalibration& calibration,
                                const CrossValidation* cv = nullptr);

}  // namespace seat_agent
