#include "recording/files.hpp"

#include <fstream>
#include <sstream>

namespace seat_agent {

CalibrationSet load_calibration_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CalibrationError(path + ": cannot open calibration file");
  std::stringstream text;
  text << in.rdbuf();
  return CalibrationSet::from_json_text(text.str(), path);
}

void save_calibration_file(const std::string& path, const CalibrationSet& calibration) {
  calibration.validate(path);
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  if (!out) throw CalibrationError(path + ": cannot create calibration file");
  out << calibration.to_json_text();
  if (!out.flush()) throw CalibrationError(path + ": write failed");
}

}  // namespace seat_agent
