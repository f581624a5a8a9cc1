// A per-cell calibration of any grid mat that reads raw counts (docs/sensing.md "Calibrating any
// grid mat"): each cell maps its count to a load in the unit the mat was calibrated in. Applying
// it is pure and allocation-free per frame; loads outside what the cell was calibrated on are
// clamped to the calibrated end and flagged, never extrapolated.
//
//   seat_agent::CalibratedGrid out;
//   seat_agent::apply_grid_calibration(calibration, counts, out);  // counts row-major
//   if (out.flags[k] & seat_agent::kCellSaturated) ...;            // out.load[k] is clamped
//
// Fitting one is in grid_calibration_fit.hpp; the file format in recording/grid_calibration_file.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace seat_agent {

class GridCalibrationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class GridCalibrationMethod : std::uint8_t {
  kMonotone,     // PCHIP through the cell's isotonic (count, load) knots
  kPowerShrunk,  // load = a g^b, g = count / (full scale - count), shrunk toward the mat's curve
  kExponential,  // load = a exp(b count) + c, least squares per cell (the willowec mat's own)
};
std::string_view to_string(GridCalibrationMethod method);  // "monotone" | "power" | "exponential"
std::optional<GridCalibrationMethod> parse_grid_calibration_method(std::string_view text);

// One cell's count -> load map. Only the fields of the calibration's method are used.
struct CellCalibration {
  bool calibrated = false;  // false: the cell did not respond to load (flat); it reads no load
  double count_min = 0, count_max = 0;  // the counts it was calibrated on
  std::vector<double> knot_counts;      // kMonotone: strictly increasing
  std::vector<double> knot_loads;       // kMonotone: non-decreasing
  std::vector<double> knot_slopes;      // kMonotone: PCHIP slopes, derived (not stored in files)
  double a = 0, b = 0, c = 0;           // kPowerShrunk: a, b; kExponential: a, b, c
};

enum GridCellFlag : std::uint8_t {
  kCellSaturated = 1u << 0,     // count at or above the saturation count: clamped at the top
  kCellBelowRange = 1u << 1,    // below the cell's calibrated counts (range not down to 0 load)
  kCellAboveRange = 1u << 2,    // above the cell's calibrated counts or loads: clamped
  kCellUncalibrated = 1u << 3,  // the cell did not respond during calibration: no load (NaN)
  kCellNoReading = 1u << 4,     // the count is not a number
};

struct GridCalibration {
  static constexpr int kFormatVersion = 1;

  int rows = 0, cols = 0;
  std::string unit = "kPa";  // of the loads and so of every load read
  GridCalibrationMethod method = GridCalibrationMethod::kMonotone;
  double load_min = 0, load_max = 0;   // the calibrated range: the smallest and largest load
  double saturation_counts = 0;        // a count at or above it is saturated
  double full_scale_counts = 0;        // kPowerShrunk: the divider's ceiling, > saturation_counts
  std::vector<CellCalibration> cells;  // row-major, row 0 = the first line of the grid files

  std::size_t cell_count() const { return cells.size(); }
  // The load at one cell for a count, clamped to the calibrated range; flags get GridCellFlag bits.
  double load_at(std::size_t cell, double count, std::uint8_t& flags) const;
  // Derives the PCHIP slopes of kMonotone cells (after building or parsing one).
  void prepare();
  // Throws GridCalibrationError("<origin>: ...") if sizes or values are inconsistent.
  void validate(const std::string& origin) const;
};

// One frame through a calibration: loads in the calibration's unit (NaN where uncalibrated or no
// reading) and per-cell flags, with the counts per flag.
struct CalibratedGrid {
  std::vector<double> load;
  std::vector<std::uint8_t> flags;
  int saturated = 0, below_range = 0, above_range = 0, uncalibrated = 0, no_reading = 0;
};

// counts.size() must equal calibration.cell_count(); out is resized once and reused after.
void apply_grid_calibration(const GridCalibration& calibration, std::span<const double> counts,
                            CalibratedGrid& out);

}  // namespace seat_agent
