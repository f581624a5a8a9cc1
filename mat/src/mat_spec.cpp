#include "mat/mat_spec.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <set>

#include "common/files.hpp"
#include "common/json_fields.hpp"

namespace mat {
namespace {

struct ThesisSensor {
  int id, row, col, curve_number;
  double gain;
};

// sensor ID, along-spine row (Table 4-6 column I..XII -> 0..11), across col (Table 4-6 row
// I..VI -> 0..5), calibration curve F1..F7 (Table 4-5), gain at 1.57 N (Table A-0-1).
constexpr ThesisSensor kThesisSensors[72] = {
    {1, 11, 2, 3, 0.31},  {2, 11, 1, 2, 0.53},  {3, 11, 0, 3, 0.5},   {4, 9, 0, 1, 0.25},
    {5, 9, 1, 3, 0.6},    {6, 9, 2, 2, 0.66},   {7, 7, 0, 3, 0.42},   {8, 7, 1, 1, 0.49},
    {9, 7, 2, 4, 0.38},   {10, 0, 2, 2, 0.98},  {11, 0, 1, 1, 1.18},  {12, 0, 0, 1, 1.13},
    {13, 2, 0, 3, 1.0},   {14, 2, 1, 2, 1.04},  {15, 2, 2, 2, 0.89},  {16, 4, 0, 5, 0.89},
    {17, 4, 1, 3, 0.89},  {18, 4, 2, 3, 0.54},  {19, 10, 2, 2, 0.51}, {20, 10, 1, 3, 0.42},
    {21, 10, 0, 4, 0.53}, {22, 8, 0, 4, 0.44},  {23, 8, 1, 3, 0.54},  {24, 8, 2, 3, 0.43},
    {25, 6, 0, 1, 0.43},  {26, 6, 1, 2, 0.58},  {27, 6, 2, 2, 0.5},   {28, 1, 2, 4, 0.81},
    {29, 1, 1, 5, 0.81},  {30, 1, 0, 3, 0.89},  {31, 3, 0, 3, 0.66},  {32, 3, 1, 1, 0.79},
    {33, 3, 2, 4, 0.86},  {34, 5, 0, 3, 0.91},  {35, 5, 1, 2, 1.13},  {36, 5, 2, 3, 0.81},
    {37, 0, 3, 2, 1.4},   {38, 0, 4, 2, 1.22},  {39, 0, 5, 2, 1.28},  {40, 2, 5, 3, 0.98},
    {41, 2, 4, 1, 1.55},  {42, 2, 3, 3, 1.14},  {43, 4, 3, 2, 1.35},  {44, 4, 4, 4, 1.38},
    {45, 4, 5, 3, 1.09},  {46, 11, 3, 1, 1.56}, {47, 11, 4, 2, 1.52}, {48, 11, 5, 4, 1.25},
    {49, 9, 5, 3, 1.3},   {50, 9, 4, 4, 1.46},  {51, 9, 3, 2, 1.27},  {52, 7, 5, 2, 1.64},
    {53, 7, 4, 3, 1.39},  {54, 7, 3, 3, 1.37},  {55, 1, 3, 3, 1.19},  {56, 1, 4, 2, 1.4},
    {57, 1, 5, 3, 1.75},  {58, 3, 5, 4, 1.21},  {59, 3, 4, 4, 1.47},  {60, 3, 3, 3, 1.4},
    {61, 5, 5, 1, 1.16},  {62, 5, 4, 3, 1.27},  {63, 5, 3, 2, 1.61},  {64, 10, 3, 7, 0.91},
    {65, 10, 4, 6, 1.13}, {66, 10, 5, 3, 1.51}, {67, 8, 5, 3, 1.39},  {68, 8, 4, 5, 0.99},
    {69, 8, 3, 6, 0.79},  {70, 6, 5, 3, 1.52},  {71, 6, 4, 3, 1.28},  {72, 6, 3, 2, 1.14},
};

// Table 4-4: hyperelastic calibration on PU core + ballistic gel, F = a + bG + cG^2 + dG^3.
struct ThesisCurve {
  const char* name;
  int reference_sensor_id;
  double a, b, c, d;
};
constexpr ThesisCurve kThesisCurves[7] = {
    {"F1", 61, 0, 3.14e-02, -6.79e-05, 6.50e-08}, {"F2", 38, 0, 1.62e-02, -4.29e-06, 8.64e-09},
    {"F3", 55, 0, 2.36e-02, -1.57e-05, 9.29e-09}, {"F4", 58, 0, 2.48e-02, -3.37e-05, 1.98e-08},
    {"F5", 29, 0, 3.38e-02, 8.99e-06, -3.62e-08}, {"F6", 25, 0, 5.83e-02, -1.24e-04, 1.32e-07},
    {"F7", 64, 0, 3.71e-02, -7.58e-05, 6.02e-08},
};

// Default region map on the 12 x 6 grid (thesis Table 3-2 / A-0-4 sizes, rounded to the pitch):
// A1 upper back: top 2 rows; A2 / A3 sides: outer columns below A1; A4 mid back and A5 lumbar:
// the 4 inner columns, 5 rows each, A5 at the bottom above the seat pan.
Region thesis_region(int row, int col) {
  if (row >= 10) return Region::kA1;
  if (col == 0) return Region::kA2;
  if (col == 5) return Region::kA3;
  return row >= 5 ? Region::kA4 : Region::kA5;
}

[[noreturn]] void fail(const std::string& origin, const std::string& what) {
  common::json_fail<MatSpecError>(origin, what);
}

template <typename T>
T field(const nlohmann::json& object, const char* key, const std::string& where) {
  return common::json_field<T, MatSpecError>(object, key, where);
}

double positive(double value, const char* key, const std::string& where) {
  if (!std::isfinite(value) || value <= 0) {
    fail(where, std::string("field '") + key + "' must be a finite number > 0");
  }
  return value;
}

}  // namespace

std::string_view to_string(Region region) {
  static constexpr std::array<std::string_view, kRegionCount> kNames{"A1", "A2", "A3", "A4", "A5"};
  return kNames[static_cast<std::size_t>(region)];
}

std::optional<Region> parse_region(std::string_view text) {
  for (std::size_t i = 0; i < kRegionCount; ++i) {
    if (to_string(static_cast<Region>(i)) == text) return static_cast<Region>(i);
  }
  return std::nullopt;
}

double CalibrationCurve::valid_max_conductance_us(double max_force_n) const {
  // First positive root of dF/dG = b + 2cG + 3dG^2.
  double first_max = std::numeric_limits<double>::infinity();
  if (d != 0) {
    const double disc = 4 * c * c - 12 * d * b;
    if (disc >= 0) {
      for (const double root :
           {(-2 * c - std::sqrt(disc)) / (6 * d), (-2 * c + std::sqrt(disc)) / (6 * d)}) {
        if (root > 0) first_max = std::min(first_max, root);
      }
    }
  } else if (c < 0) {
    first_max = -b / (2 * c);
  }
  // Where the curve reaches the force range's end, if that comes first (bisection: monotonic).
  double lo = 0, hi = std::isfinite(first_max) ? first_max : 1e5;
  if (force_n(hi) <= max_force_n) return hi;
  for (int i = 0; i < 100; ++i) {
    const double mid = 0.5 * (lo + hi);
    (force_n(mid) < max_force_n ? lo : hi) = mid;
  }
  return lo;
}

MatSpec MatSpec::thesis() {
  MatSpec spec;
  spec.name = "thesis-g5000-backrest";
  spec.rows = 12;
  spec.cols = 6;
  spec.pitch_along_m = 0.04;
  spec.pitch_across_m = 0.08;
  spec.active_area_m2 = 1.69e-4;
  spec.max_force_n = 98.1;
  for (const ThesisCurve& c : kThesisCurves) {
    spec.curves.push_back({c.name, c.a, c.b, c.c, c.d, c.reference_sensor_id});
  }
  for (const ThesisSensor& s : kThesisSensors) {
    spec.sensors.push_back(
        {s.id, s.row, s.col, s.curve_number - 1, thesis_region(s.row, s.col), s.gain});
  }
  spec.validate("embedded thesis mat");
  return spec;
}

int MatSpec::sensor_id_at(int row, int col) const {
  if (row < 0 || row >= rows || col < 0 || col >= cols) return 0;
  return grid_[static_cast<std::size_t>(row * cols + col)];
}

void MatSpec::validate(const std::string& origin) const {
  if (rows <= 0 || cols <= 0 || rows * cols > 65536)
    fail(origin, "rows and cols must be 1..65536 cells");
  positive(pitch_along_m, "pitch_along_m", origin);
  positive(pitch_across_m, "pitch_across_m", origin);
  positive(active_area_m2, "active_area_m2", origin);
  positive(max_force_n, "max_force_n", origin);
  if (curves.empty()) fail(origin, "no calibration curves");
  if (sensors.empty()) fail(origin, "no sensors");
  std::vector<int> grid(static_cast<std::size_t>(rows * cols), 0);
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const SensorSpec& s = sensors[i];
    const std::string where = origin + ": sensor " + std::to_string(i + 1);
    if (s.id != static_cast<int>(i + 1)) {
      fail(where, "IDs must run 1..N in order (found " + std::to_string(s.id) + ")");
    }
    if (s.row < 0 || s.row >= rows || s.col < 0 || s.col >= cols) {
      fail(where, "place (" + std::to_string(s.row) + ", " + std::to_string(s.col) +
                      ") is outside the " + std::to_string(rows) + " x " + std::to_string(cols) +
                      " grid");
    }
    int& cell = grid[static_cast<std::size_t>(s.row * cols + s.col)];
    if (cell != 0) fail(where, "shares its place with sensor " + std::to_string(cell));
    cell = s.id;
    if (s.curve < 0 || s.curve >= static_cast<int>(curves.size())) fail(where, "unknown curve");
    if (!std::isfinite(s.normalization_gain) || s.normalization_gain <= 0) {
      fail(where, "normalization_gain must be > 0");
    }
  }
  const_cast<MatSpec*>(this)->grid_ = std::move(grid);  // a cache derived from sensors
}

MatSpec MatSpec::load(const std::string& path) {
  const std::optional<std::string> text = common::read_file(path);
  if (!text) throw MatSpecError(path + ": cannot open mat file");
  return from_json_text(*text, path);
}

MatSpec MatSpec::from_json_text(std::string_view text, const std::string& origin) {
  const nlohmann::json root = common::json_document<MatSpecError>(text, origin, "seat-mat");
  if (field<int>(root, "version", origin) != 1) fail(origin, "unsupported 'version' (expected 1)");
  MatSpec spec;
  spec.name = field<std::string>(root, "name", origin);
  spec.rows = field<int>(root, "rows", origin);
  spec.cols = field<int>(root, "cols", origin);
  spec.pitch_along_m = field<double>(root, "pitch_along_m", origin);
  spec.pitch_across_m = field<double>(root, "pitch_across_m", origin);
  spec.active_area_m2 = field<double>(root, "active_area_m2", origin);
  spec.max_force_n = field<double>(root, "max_force_n", origin);
  const auto curves = field<nlohmann::json>(root, "curves", origin);
  if (!curves.is_array()) fail(origin, "'curves' must be an array");
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const std::string where = origin + ": curves[" + std::to_string(i) + "]";
    CalibrationCurve c;
    c.name = field<std::string>(curves[i], "name", where);
    c.a = field<double>(curves[i], "a", where);
    c.b = field<double>(curves[i], "b", where);
    c.c = field<double>(curves[i], "c", where);
    c.d = field<double>(curves[i], "d", where);
    c.reference_sensor_id = curves[i].value("reference_sensor_id", 0);
    for (const double k : {c.a, c.b, c.c, c.d}) {
      if (!std::isfinite(k)) fail(where, "coefficients must be finite numbers");
    }
    spec.curves.push_back(c);
  }
  const auto sensors = field<nlohmann::json>(root, "sensors", origin);
  if (!sensors.is_array()) fail(origin, "'sensors' must be an array");
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const std::string where = origin + ": sensors[" + std::to_string(i) + "]";
    SensorSpec s;
    s.id = field<int>(sensors[i], "id", where);
    s.row = field<int>(sensors[i], "row", where);
    s.col = field<int>(sensors[i], "col", where);
    const auto curve_name = field<std::string>(sensors[i], "curve", where);
    const auto curve =
        std::find_if(spec.curves.begin(), spec.curves.end(),
                     [&](const CalibrationCurve& c) { return c.name == curve_name; });
    if (curve == spec.curves.end()) fail(where, "unknown curve '" + curve_name + "'");
    s.curve = static_cast<int>(curve - spec.curves.begin());
    const auto region_name = field<std::string>(sensors[i], "region", where);
    const auto region = parse_region(region_name);
    if (!region) fail(where, "unknown region '" + region_name + "' (expected A1..A5)");
    s.region = *region;
    s.normalization_gain = sensors[i].value("normalization_gain", 1.0);
    spec.sensors.push_back(s);
  }
  spec.validate(origin);
  return spec;
}

std::string MatSpec::to_json_text() const {
  nlohmann::ordered_json root;
  root["format"] = "seat-mat";
  root["version"] = 1;
  root["name"] = name;
  root["rows"] = rows;
  root["cols"] = cols;
  root["pitch_along_m"] = pitch_along_m;
  root["pitch_across_m"] = pitch_across_m;
  root["active_area_m2"] = active_area_m2;
  root["max_force_n"] = max_force_n;
  for (const CalibrationCurve& c : curves) {
    root["curves"].push_back({{"name", c.name},
                              {"reference_sensor_id", c.reference_sensor_id},
                              {"a", c.a},
                              {"b", c.b},
                              {"c", c.c},
                              {"d", c.d}});
  }
  for (const SensorSpec& s : sensors) {
    root["sensors"].push_back({{"id", s.id},
                               {"row", s.row},
                               {"col", s.col},
                               {"curve", curves[static_cast<std::size_t>(s.curve)].name},
                               {"region", to_string(s.region)},
                               {"normalization_gain", s.normalization_gain}});
  }
  return root.dump(2) + "\n";
}

}  // namespace mat
