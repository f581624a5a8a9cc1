#include "recording/grid_calibration_file.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "common/files.hpp"
#include "common/json_fields.hpp"

namespace seat_agent {
namespace {

constexpr const char* kFormat = "seat-grid-calibration";

template <typename T>
T field(const nlohmann::json& object, const char* key, const std::string& where) {
  return common::json_field<T, GridCalibrationError>(object, key, where);
}

nlohmann::ordered_json cell_json(const GridCalibration& cal, const CellCalibration& c) {
  if (!c.calibrated) return nullptr;
  nlohmann::ordered_json j;
  j["counts"] = {c.count_min, c.count_max};
  switch (cal.method) {
    case GridCalibrationMethod::kMonotone: {
      nlohmann::ordered_json knots = nlohmann::ordered_json::array();
      for (std::size_t i = 0; i < c.knot_counts.size(); ++i) {
        knots.push_back({c.knot_counts[i], c.knot_loads[i]});
      }
      j["knots"] = knots;
      break;
    }
    case GridCalibrationMethod::kPowerShrunk:
      j["a"] = c.a, j["b"] = c.b;
      break;
    case GridCalibrationMethod::kExponential:
      j["a"] = c.a, j["b"] = c.b, j["c"] = c.c;
      break;
  }
  return j;
}

CellCalibration parse_cell(const nlohmann::json& j, GridCalibrationMethod method,
                           const std::string& where) {
  CellCalibration c;
  if (j.is_null()) return c;
  c.calibrated = true;
  const auto counts = field<std::vector<double>>(j, "counts", where);
  if (counts.size() != 2) {
    common::json_fail<GridCalibrationError>(where, "field 'counts' needs [min, max]");
  }
  c.count_min = counts[0], c.count_max = counts[1];
  if (method == GridCalibrationMethod::kMonotone) {
    for (const auto& knot : field<std::vector<std::vector<double>>>(j, "knots", where)) {
      if (knot.size() != 2) {
        common::json_fail<GridCalibrationError>(where, "each knot is [count, load]");
      }
      c.knot_counts.push_back(knot[0]);
      c.knot_loads.push_back(knot[1]);
    }
  } else {
    c.a = field<double>(j, "a", where);
    c.b = field<double>(j, "b", where);
    if (method == GridCalibrationMethod::kExponential) c.c = field<double>(j, "c", where);
  }
  return c;
}

}  // namespace

std::string grid_calibration_to_json_text(const GridCalibration& cal, const CrossValidation* cv) {
  nlohmann::ordered_json j;
  j["format"] = kFormat;
  j["version"] = GridCalibration::kFormatVersion;
  j["rows"] = cal.rows;
  j["cols"] = cal.cols;
  j["unit"] = cal.unit;
  j["method"] = std::string(to_string(cal.method));
  j["calibrated_range"] = {{"min", cal.load_min}, {"max", cal.load_max}};
  j["saturation_counts"] = cal.saturation_counts;
  if (cal.method == GridCalibrationMethod::kPowerShrunk) {
    j["full_scale_counts"] = cal.full_scale_counts;
  }
  j["cells_order"] = "row-major, row 0 = the first line of each grid file";
  if (cv) {
    nlohmann::ordered_json methods = nlohmann::ordered_json::array();
    for (const MethodScore& s : cv->scores) {
      methods.push_back({{"method", std::string(to_string(s.method))},
                         {"median_relative_error", s.median_relative_error},
                         {"p95_relative_error", s.p95_relative_error},
                         {"samples", s.samples}});
    }
    j["cross_validation"] = {
        {"folds", cv->folds}, {"chosen", std::string(to_string(cv->best))}, {"methods", methods}};
  }
  nlohmann::ordered_json cells = nlohmann::ordered_json::array();
  for (const CellCalibration& c : cal.cells) cells.push_back(cell_json(cal, c));
  j["cells"] = cells;
  return j.dump() + "\n";
}

GridCalibration grid_calibration_from_json_text(std::string_view text, const std::string& origin) {
  const nlohmann::json root = common::json_document<GridCalibrationError>(text, origin, kFormat);
  if (field<int>(root, "version", origin) != GridCalibration::kFormatVersion) {
    common::json_fail<GridCalibrationError>(
        origin, "version must be " + std::to_string(GridCalibration::kFormatVersion));
  }
  GridCalibration cal;
  cal.rows = field<int>(root, "rows", origin);
  cal.cols = field<int>(root, "cols", origin);
  cal.unit = field<std::string>(root, "unit", origin);
  const auto method = parse_grid_calibration_method(field<std::string>(root, "method", origin));
  if (!method) {
    common::json_fail<GridCalibrationError>(origin,
                                            "method must be monotone, power or exponential");
  }
  cal.method = *method;
  const auto range = field<nlohmann::json>(root, "calibrated_range", origin);
  cal.load_min = field<double>(range, "min", origin + ": calibrated_range");
  cal.load_max = field<double>(range, "max", origin + ": calibrated_range");
  cal.saturation_counts = field<double>(root, "saturation_counts", origin);
  if (cal.method == GridCalibrationMethod::kPowerShrunk) {
    cal.full_scale_counts = field<double>(root, "full_scale_counts", origin);
  }
  const auto cells = field<nlohmann::json>(root, "cells", origin);
  if (!cells.is_array()) common::json_fail<GridCalibrationError>(origin, "cells must be an array");
  for (std::size_t k = 0; k < cells.size(); ++k) {
    cal.cells.push_back(
        parse_cell(cells[k], cal.method, origin + ": cells[" + std::to_string(k) + "]"));
  }
  cal.validate(origin);
  cal.prepare();
  return cal;
}

GridCalibration load_grid_calibration_file(const std::string& path) {
  const auto text = common::read_file(path);
  if (!text) throw GridCalibrationError(path + ": cannot read calibration file");
  return grid_calibration_from_json_text(*text, path);
}

void save_grid_calibration_file(const std::string& path, const GridCalibration& calibration,
                                const CrossValidation* cv) {
  calibration.validate(path);
  if (auto error =
          common::write_file_atomically(path, grid_calibration_to_json_text(calibration, cv))) {
    throw GridCalibrationError(*error);
  }
}

}  // namespace seat_agent
