#include "recording/calibration_grids.hpp"

#include <filesystem>
#include <regex>

#include "common/numbers.hpp"

namespace seat_agent {
namespace {

CsvOptions raw_counts(CsvOptions o) {
  o.units = PressureUnit::kCounts;
  o.scale = 1.0;
  o.bottom_first = true;  // row 0 = the first line read
  o.max_frames = 0;
  return o;
}

void throw_first_problem(const CsvFrames& frames) {
  if (!frames.problems.empty()) throw GridCalibrationError(frames.problems.front());
}

std::vector<double> loads_of(const std::vector<std::string>& paths,
                             const CalibrationGridOptions& o) {
  std::vector<double> loads;
  if (!o.loads.empty()) {
    if (o.loads.size() != paths.size()) {
      const std::size_t at = std::min(o.loads.size(), paths.size() - 1);
      throw GridCalibrationError(
          paths[at] + ": " + (o.loads.size() < paths.size() ? "no load: " : "") + "--loads gives " +
          std::to_string(o.loads.size()) + " loads for " + std::to_string(paths.size()) + " files");
    }
    loads = o.loads;
  } else if (!o.loads_from_name.empty()) {
    for (const std::string& path : paths)
      loads.push_back(load_from_file_name(path, o.loads_from_name));
  } else {
    throw GridCalibrationError(paths.front() +
                               ": no load: give --loads (one per file) or --loads-from-name");
  }
  for (double& load : loads) load *= o.load_scale;
  return loads;
}

}  // namespace

double load_from_file_name(const std::string& path, const std::string& pattern) {
  std::regex re;
  try {
    re = std::regex(pattern, std::regex::ECMAScript);
  } catch (const std::regex_error& error) {
    throw GridCalibrationError("--loads-from-name '" + pattern + "': " + error.what());
  }
  if (re.mark_count() < 1) {
    throw GridCalibrationError("--loads-from-name '" + pattern + "' has no capture group");
  }
  const std::string name = std::filesystem::path(path).filename().string();
  std::smatch match;
  if (!std::regex_search(name, match, re)) {
    throw GridCalibrationError(path + ": no load: the name does not match '" + pattern + "'");
  }
  const auto load = common::parse_number<double>(match[1].str());
  if (!load) {
    throw GridCalibrationError(path + ": no load: '" + match[1].str() + "' is not a number");
  }
  return *load;
}

GridCalibrationData read_calibration_grids(const std::vector<std::string>& paths,
                                           const CalibrationGridOptions& o) {
  if (paths.empty()) throw GridCalibrationError("no calibration files given");
  const std::vector<double> loads = loads_of(paths, o);
  const CsvOptions csv = raw_counts(o.csv);
  GridCalibrationData data;
  if (csv.layout == CsvLayout::kMatrixPerFile) {
    // One read over all files, so the reader compares each grid's size with the first's.
    const CsvFrames frames = read_csv_grids(paths, csv, 0.0);
    throw_first_problem(frames);
    data.rows = frames.rows, data.cols = frames.cols;
    for (std::size_t f = 0; f < paths.size(); ++f) {
      data.grids.push_back({loads[f], frames.pressure_kpa[f], paths[f]});
    }
    return data;
  }
  CsvOptions per_file = csv;
  for (std::size_t f = 0; f < paths.size(); ++f) {
    const CsvFrames frames = read_csv_grids({paths[f]}, per_file, 0.0);
    throw_first_problem(frames);
    if (frames.pressure_kpa.empty()) throw GridCalibrationError(paths[f] + ": no grid in the file");
    if (f == 0) {
      // The first file fixes the grid: the later ones must carry as many fields.
      data.rows = per_file.rows = frames.rows;
      data.cols = per_file.cols = frames.cols;
      if (per_file.last_column == 0) {
        per_file.last_column = per_file.first_column - 1 + frames.rows * frames.cols;
      }
    }
    std::vector<double> mean(frames.pressure_kpa[0].size(), 0.0);
    for (const auto& frame : frames.pressure_kpa) {
      for (std::size_t k = 0; k < mean.size(); ++k) mean[k] += frame[k];
    }
    for (double& v : mean) v /= static_cast<double>(frames.pressure_kpa.size());
    data.grids.push_back({loads[f], std::move(mean), paths[f]});
  }
  return data;
}

}  // namespace seat_agent
