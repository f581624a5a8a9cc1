#include "calibrate_grid.hpp"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "recording/calibration_grids.hpp"
#include "recording/csv_grid.hpp"
#include "recording/grid_calibration_file.hpp"
#include "sensing/grid_calibration_fit.hpp"

namespace lab {
namespace {

// The top count of the narrowest ADC that could have produced every count read (8-bit: 255).
double adc_top_counts(const seat_agent::GridCalibrationData& data) {
  double top = 0;
  for (const auto& grid : data.grids) {
    for (double c : grid.counts) top = std::max(top, c);
  }
  double full = 1;
  while (full - 1 < top) full *= 2;
  return full - 1;
}

seat_agent::CsvOptions csv_options(const GridCalibrateOptions& o) {
  seat_agent::CsvOptions csv;
  csv.layout = *seat_agent::parse_csv_layout(o.layout);
  csv.rows = o.rows;
  csv.cols = o.cols;
  if (!o.columns.empty()) {
    const auto colon = o.columns.find(':');
    try {
      csv.first_column = std::stoi(o.columns.substr(0, colon));
      csv.last_column =
          colon == std::string::npos ? csv.first_column : std::stoi(o.columns.substr(colon + 1));
    } catch (const std::exception&) {
      throw std::runtime_error("--columns: expected A:B, got '" + o.columns + "'");
    }
  }
  return csv;
}

}  // namespace

void add_grid_calibrate_options(CLI::App& command, GridCalibrateOptions& o) {
  command.add_option("--layout", o.layout, "CSV: matrix (a grid per file) | line (frames)")
      ->check(CLI::IsMember({"line", "matrix"}));
  command.add_option("--columns", o.columns, "CSV line layout: fields A:B (1-based, inclusive)");
  command.add_option("--rows", o.rows, "CSV grid rows");
  command.add_option("--cols", o.cols, "CSV grid columns");
  command.add_option("--loads-from-name", o.loads_from_name,
                     "CSV: regex on each file name, its first capture group is the load");
  command.add_option("--load-scale", o.load_scale, "CSV: every load is multiplied by it");
  command.add_option("--unit", o.unit, "CSV: unit of the loads (after --load-scale)")
      ->check(CLI::IsMember({"kPa", "Pa", "psi", "mmHg", "N"}));
  command
      .add_option("--method", o.method,
                  "CSV: auto (cross-validated) | monotone | power | "
                  "exponential")
      ->check(CLI::IsMember({"auto", "monotone", "power", "exponential"}));
  command.add_option("--saturation-counts", o.saturation_counts,
                     "CSV: counts at or above it are saturated (default: the ADC's top count)");
  command.add_option("--flat-span-counts", o.flat_span_counts,
                     "CSV: a cell whose counts move less than this over the loads is flat");
}

int run_calibrate_grid(const std::vector<std::string>& files, const std::vector<double>& loads,
                       const GridCalibrateOptions& o, const std::string& out, bool json) {
  seat_agent::CalibrationGridOptions in;
  in.csv = csv_options(o);
  in.loads = loads;
  in.loads_from_name = o.loads_from_name;
  in.load_scale = o.load_scale;
  const seat_agent::GridCalibrationData data = seat_agent::read_calibration_grids(files, in);
  seat_agent::GridFitOptions fit;
  fit.unit = o.unit;
  fit.saturation_counts = o.saturation_counts > 0 ? o.saturation_counts : adc_top_counts(data);
  fit.flat_span_counts = o.flat_span_counts;
  const seat_agent::CrossValidation cv =
      seat_agent::cross_validate(data, seat_agent::kAllGridMethods, fit);
  const seat_agent::GridCalibrationMethod method =
      o.method == "auto" ? cv.best : *seat_agent::parse_grid_calibration_method(o.method);
  const seat_agent::GridCalibration cal = seat_agent::fit_grid_calibration(data, method, fit);
  int calibrated = 0;
  for (const auto& cell : cal.cells) calibrated += cell.calibrated;
  if (!out.empty()) seat_agent::save_grid_calibration_file(out, cal, &cv);
  if (json) {
    nlohmann::ordered_json j;
    j["files"] = files.size();
    j["rows"] = cal.rows;
    j["cols"] = cal.cols;
    j["unit"] = cal.unit;
    j["calibrated_range"] = {{"min", cal.load_min}, {"max", cal.load_max}};
    j["saturation_counts"] = cal.saturation_counts;
    j["folds"] = cv.folds;
    for (const auto& s : cv.scores) {
      j["cross_validation"][std::string(seat_agent::to_string(s.method))] = {
          {"median_relative_error", s.median_relative_error},
          {"p95_relative_error", s.p95_relative_error},
          {"samples", s.samples}};
    }
    j["chosen_by_cross_validation"] = std::string(seat_agent::to_string(cv.best));
    j["method"] = std::string(seat_agent::to_string(method));
    j["cells_calibrated"] = calibrated;
    j["cells_flat"] = static_cast<int>(cal.cell_count()) - calibrated;
    std::printf("%s\n", j.dump().c_str());
  } else {
    std::printf("%zu grids of %d x %d, loads %g..%g %s, saturation at %g counts\n", files.size(),
                cal.rows, cal.cols, cal.load_min, cal.load_max, cal.unit.c_str(),
                cal.saturation_counts);
    std::printf("leave-one-load-out over %zu loads, relative error of the load read:\n", cv.folds);
    std::printf("  %-12s %8s %8s %9s\n", "method", "median", "p95", "samples");
    for (const auto& s : cv.scores) {
      std::printf("  %-12s %7.2f%% %7.2f%% %9zu%s\n",
                  std::string(seat_agent::to_string(s.method)).c_str(),
                  100 * s.median_relative_error, 100 * s.p95_relative_error, s.samples,
                  s.method == cv.best ? "  <- chosen" : "");
    }
    std::printf("method %s: %d cells calibrated, %d flat\n",
                std::string(seat_agent::to_string(method)).c_str(), calibrated,
                static_cast<int>(cal.cell_count()) - calibrated);
  }
  if (!out.empty()) std::fprintf(stderr, "seat-lab calibrate: wrote %s\n", out.c_str());
  return 0;
}

}  // namespace lab
