// The pressure mat as data: grid, pitch, sensor IDs and their places, active area, regions and
// calibration curves. The thesis mat (thesis §4.2, Tables 3-2, 4-4, 4-5, 4-6, A-0-1) is the
// embedded default; other mats load from a JSON file (config/mats/README.md), so the simulator
// and the sensing pipeline serve any mat with the same code.
//
//   const mat::MatSpec spec = mat::MatSpec::thesis();
//   const mat::SensorSpec& s = spec.sensor(12);            // by sensor ID
//   int id = spec.sensor_id_at(/*row=*/0, /*col=*/2);      // row 0 = bottom (lumbar end)
//   mat::MatSpec other = mat::MatSpec::load("config/mats/thesis.json");  // throws MatSpecError
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace mat {

// Backrest regions (thesis Table 3-2): A1 upper back, A2/A3 sides, A4 mid back, A5 lumbar.
enum class Region : std::uint8_t { kA1 = 0, kA2 = 1, kA3 = 2, kA4 = 3, kA5 = 4 };
inline constexpr std::size_t kRegionCount = 5;
std::string_view to_string(Region region);  // "A1".."A5"
std::optional<Region> parse_region(std::string_view text);

// F [N] = a + b G + c G^2 + d G^3 with G in microsiemens (thesis Eq. 4-10, Table 4-4).
struct CalibrationCurve {
  std::string name;  // "F1".."F7"
  double a = 0, b = 0, c = 0, d = 0;
  int reference_sensor_id = 0;  // the sensor it was measured on
  double force_n(double conductance_us) const {
    const double g = conductance_us;
    return a + g * (b + g * (c + g * d));
  }
  // The end of the curve's valid range: its first maximum, or where it reaches max_force_n
  // when it rises monotonically. Beyond it the curve is clamped and the reading flagged.
  double valid_max_conductance_us(double max_force_n) const;
};

struct SensorSpec {
  int id = 0;     // 1-based sensor ID as the boards number them
  int row = 0;    // along the spine, 0 = bottom (lumbar end)
  int col = 0;    // across the back, 0 = passenger's left
  int curve = 0;  // index into MatSpec::curves
  Region region = Region::kA4;
  double normalization_gain = 1.0;  // gain at the first normalization load (Table A-0-1)
};

class MatSpecError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct MatSpec {
  std::string name;
  int rows = 0;              // along the spine
  int cols = 0;              // across
  double pitch_along_m = 0;  // centre to centre along the spine
  double pitch_across_m = 0;
  double active_area_m2 = 0;        // one FSR's active area (FSR 402: 1.69e-4 m^2)
  double max_force_n = 0;           // FSR force range upper end
  std::vector<SensorSpec> sensors;  // in sensor-ID order: sensors[i].id == i + 1
  std::vector<CalibrationCurve> curves;

  // The embedded thesis mat.
  static MatSpec thesis();
  // Reads and validates a mat file; MatSpecError says which file, which field and what is wrong.
  static MatSpec load(const std::string& path);
  static MatSpec from_json_text(std::string_view text, const std::string& origin);
  std::string to_json_text() const;

  std::size_t sensor_count() const { return sensors.size(); }
  const SensorSpec& sensor(int id) const { return sensors.at(static_cast<std::size_t>(id - 1)); }
  // 0 if no sensor sits there.
  int sensor_id_at(int row, int col) const;
  // Centre of a sensor in metres from the mat's bottom-left sensor.
  double x_m(const SensorSpec& s) const { return s.col * pitch_across_m; }
  double y_m(const SensorSpec& s) const { return s.row * pitch_along_m; }
  // A_e of thesis Eq. 3-24: the area one element stands for.
  double element_area_m2() const { return pitch_along_m * pitch_across_m; }
  // Throws MatSpecError if inconsistent (IDs, places, curve indices, sizes).
  void validate(const std::string& origin) const;

 private:
  std::vector<int> grid_;  // row * cols + col -> sensor ID (0: none); built by validate()
};

}  // namespace mat
