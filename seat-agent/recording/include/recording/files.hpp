// File adapters for sensing values: calibration sets (docs/sensing.md "Calibration-set file")
// and whole text files. Part of seat_recording so seat_sensing stays free of I/O.
//
//   seat_agent::CalibrationSet cal =
//   seat_agent::load_calibration_file("config/calibration/x.json");
//   seat_agent::save_calibration_file("new.json", cal);      // both throw CalibrationError
#pragma once

#include <string>

#include "sensing/calibration_set.hpp"

namespace seat_agent {

CalibrationSet load_calibration_file(const std::string& path);
void save_calibration_file(const std::string& path, const CalibrationSet& calibration);

}  // namespace seat_agent
