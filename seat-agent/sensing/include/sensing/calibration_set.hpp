// What the agent believes about each sensor's sensitivity: normalization gains at r load points
// (thesis Eq. 4-3/4-4, N_i = f_mean / f_i), the calibration curve assigned to each sensor
// (Eq. 4-10, Table 4-5) and the curves themselves (Table 4-4), each with its valid range.
//
// A CalibrationSet is a value: the maintenance procedures (normalization, curve fitting) produce
// new ones, the pipeline takes one at construction. It is versioned and travels as JSON
// (docs/sensing.md "Calibration-set file"); file reading lives in seat_recording
// (recording/files.hpp), parsing and printing here.
//
//   const mat::MatSpec spec = mat::MatSpec::thesis();
//   seat_agent::CalibrationSet cal = seat_agent::CalibrationSet::from_mat(spec);
//   double f_n = cal.force_n(/*sensor_index=*/0, /*conductance_us=*/300.0);  // N_i(F) curve_i(G)
//   std::string text = cal.to_json_text();
#pragma once

#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "mat/mat_spec.hpp"

namespace seat_agent {

class CalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// F [N] = a + b G + c G^2 + d G^3, G in microsiemens, valid for 0 <= G <= valid_max_conductance_us.
struct CurveCalibration {
  std::string name;
  double a = 0, b = 0, c = 0, d = 0;
  double valid_max_conductance_us = 0;
  double force_n(double conductance_us) const {
    const double g = conductance_us;
    return a + g * (b + g * (c + g * d));
  }
  // The conductance in [0, valid max] at which the curve gives force_n (bisection: the curve is
  // monotonic there); clamped to the range ends.
  double conductance_us_for(double force_n) const;
};

struct CalibrationSet {
  static constexpr int kFormatVersion = 1;

  std::string id;        // free text, e.g. "thesis-default" or "normalized 2025-03-01 seat 12C"
  std::string mat_name;  // the MatSpec::name it belongs to
  // The seat unit it was measured on (common/unit_serial.hpp); empty: not said (the factory
  // default, or a set made before units were named). JSON "unit", absent when empty.
  std::string unit_serial;
  // Normalization load points in N per sensor, strictly increasing (r >= 1). With r = 1 the gain
  // is constant in load.
  std::vector<double> load_points_n;
  std::vector<CurveCalibration> curves;
  // Per sensor, in sensor-ID order (index = ID - 1):
  std::vector<int> curve_of_sensor;  // index into curves
  std::vector<double> gains;         // row-major [sensor][load point], N_i at each load point

  // The thesis default: Table 4-4 curves, Table 4-5 assignment, Table A-0-1 gains at 1.57 N,
  // curves valid up to their first maximum or the mat's max force (mat::CalibrationCurve).
  static CalibrationSet from_mat(const mat::MatSpec& spec);
  // Parses and validates; CalibrationError says origin (file), field and what is wrong.
  static CalibrationSet from_json_text(std::string_view text, const std::string& origin);
  std::string to_json_text() const;
  // Throws CalibrationError if sizes, indices or values are inconsistent, or if it does not fit
  // the mat (sensor count).
  void validate(const std::string& origin, const mat::MatSpec* spec = nullptr) const;

  std::size_t sensor_count() const { return curve_of_sensor.size(); }
  std::size_t load_point_count() const { return load_points_n.size(); }
  double gain(std::size_t sensor_index, std::size_t load_point) const {
    return gains[sensor_index * load_points_n.size() + load_point];
  }
  // Reference (slow) evaluation of the full model, for tests and tools: the corrected force F
  // that solves F = N_i(F) curve_i(min(G, valid max)), N_i PCHIP-interpolated in load.
  double force_n(std::size_t sensor_index, double conductance_us) const;
};

// Solves F = N(F) raw_force_n for F, N PCHIP over (load_points_n, gains_at_points, slopes): the
// simulator's convention is that a sensor with gain N reads the curve force F_true / N(F_true).
// Newton steps, at most 8 (r = 1: one multiplication). No allocation.
double normalized_force_n(std::span<const double> load_points_n,
                          std::span<const double> gains_at_points, std::span<const double> slopes,
                          double raw_force_n);

}  // namespace seat_agent
