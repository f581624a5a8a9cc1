#include "sensing/calibration_set.hpp"

#include <cmath>
#include <nlohmann/json.hpp>

#include "common/json_fields.hpp"
#include "common/unit_serial.hpp"
#include "sensing/pchip.hpp"

namespace seat_agent {
namespace {

[[noreturn]] void fail(const std::string& where, const std::string& what) {
  common::json_fail<CalibrationError>(where, what);
}

template <typename T>
T field(const nlohmann::json& object, const char* key, const std::string& where) {
  return common::json_field<T, CalibrationError>(object, key, where);
}

}  // namespace

double CurveCalibration::conductance_us_for(double force) const {
  double lo = 0.0, hi = valid_max_conductance_us;
  if (force <= force_n(lo)) return lo;
  if (force >= force_n(hi)) return hi;
  for (int i = 0; i < 80; ++i) {  // 80 halvings: below 1e-20 of the range
    const double mid = 0.5 * (lo + hi);
    (force_n(mid) < force ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double normalized_force_n(std::span<const double> load_points_n,
                          std::span<const double> gains_at_points, std::span<const double> slopes,
                          double raw_force_n) {
  if (load_points_n.size() == 1) return gains_at_points[0] * raw_force_n;
  // h(F) = F - N(F) raw; h'(F) = 1 - N'(F) raw. Start from the gain at the raw reading.
  double f = pchip_eval(load_points_n, gains_at_points, slopes, raw_force_n) * raw_force_n;
  for (int i = 0; i < 8; ++i) {
    double dn = 0.0;
    const double n = pchip_eval(load_points_n, gains_at_points, slopes, f, &dn);
    const double h = f - n * raw_force_n;
    double dh = 1.0 - dn * raw_force_n;
    if (dh < 0.1) dh = 1.0;  // nearly flat or folded F/N(F): fall back to a fixed-point step
    const double step = h / dh;
    f -= step;
    if (std::abs(step) <= 1e-12 * (1.0 + std::abs(f))) break;
  }
  return f;
}

CalibrationSet CalibrationSet::from_mat(const mat::MatSpec& spec) {
  CalibrationSet cal;
  cal.id = "thesis-default";
  cal.mat_name = spec.name;
  cal.load_points_n = {1.57};  // Table A-0-1: gains measured under 160 g per sensor
  for (const mat::CalibrationCurve& c : spec.curves) {
    cal.curves.push_back(
        {c.name, c.a, c.b, c.c, c.d, c.valid_max_conductance_us(spec.max_force_n)});
  }
  for (const mat::SensorSpec& s : spec.sensors) {
    cal.curve_of_sensor.push_back(s.curve);
    cal.gains.push_back(s.normalization_gain);
  }
  cal.validate("calibration from mat '" + spec.name + "'", &spec);
  return cal;
}

void CalibrationSet::validate(const std::string& origin, const mat::MatSpec* spec) const {
  if (load_points_n.empty()) fail(origin, "field 'load_points_n' needs at least one load point");
  for (std::size_t k = 0; k < load_points_n.size(); ++k) {
    if (!std::isfinite(load_points_n[k]) || load_points_n[k] <= 0 ||
        (k > 0 && load_points_n[k] <= load_points_n[k - 1])) {
      fail(origin, "field 'load_points_n' must be finite, > 0 and strictly increasing");
    }
  }
  if (curves.empty()) fail(origin, "field 'curves' is empty");
  for (const CurveCalibration& c : curves) {
    for (const double k : {c.a, c.b, c.c, c.d}) {
      if (!std::isfinite(k)) fail(origin + ": curve " + c.name, "coefficients must be finite");
    }
    if (!std::isfinite(c.valid_max_conductance_us) || c.valid_max_conductance_us <= 0) {
      fail(origin + ": curve " + c.name, "valid_max_conductance_us must be finite and > 0");
    }
  }
  if (curve_of_sensor.empty()) fail(origin, "field 'sensors' is empty");
  if (gains.size() != curve_of_sensor.size() * load_points_n.size()) {
    fail(origin, "each sensor needs one gain per load point");
  }
  for (std::size_t i = 0; i < curve_of_sensor.size(); ++i) {
    const std::string where = origin + ": sensor " + std::to_string(i + 1);
    if (curve_of_sensor[i] < 0 || curve_of_sensor[i] >= static_cast<int>(curves.size())) {
      fail(where, "unknown curve");
    }
    for (std::size_t k = 0; k < load_points_n.size(); ++k) {
      const double n = gain(i, k);
      if (!std::isfinite(n) || n <= 0) fail(where, "gains must be finite and > 0");
    }
  }
  if (spec && spec->sensor_count() != curve_of_sensor.size()) {
    fail(origin, "has " + std::to_string(curve_of_sensor.size()) + " sensors but mat '" +
                     spec->name + "' has " + std::to_string(spec->sensor_count()));
  }
}

double CalibrationSet::force_n(std::size_t sensor_index, double conductance_us) const {
  const CurveCalibration& c = curves[static_cast<std::size_t>(curve_of_sensor[sensor_index])];
  const double raw = std::max(0.0, c.force_n(std::min(conductance_us, c.valid_max_conductance_us)));
  const std::size_t r = load_points_n.size();
  const std::span<const double> y(gains.data() + sensor_index * r, r);
  std::vector<double> slope(r);
  pchip_slopes(load_points_n, y, slope);
  return normalized_force_n(load_points_n, y, slope, raw);
}

CalibrationSet CalibrationSet::from_json_text(std::string_view text, const std::string& origin) {
  const nlohmann::json root =
      common::json_document<CalibrationError>(text, origin, "seat-calibration");
  if (field<int>(root, "version", origin) != kFormatVersion) {
    fail(origin, "unsupported 'version' (expected 1)");
  }
  CalibrationSet cal;
  cal.id = field<std::string>(root, "id", origin);
  cal.mat_name = field<std::string>(root, "mat", origin);
  if (root.contains("unit")) {
    cal.unit_serial = field<std::string>(root, "unit", origin);
    if (std::string why = common::unit_serial_problem(cal.unit_serial); !why.empty()) {
      fail(origin, "field 'unit' " + why);
    }
  }
  cal.load_points_n = field<std::vector<double>>(root, "load_points_n", origin);
  const auto curves = field<nlohmann::json>(root, "curves", origin);
  if (!curves.is_array()) fail(origin, "field 'curves' must be an array");
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const std::string where = origin + ": curves[" + std::to_string(i) + "]";
    CurveCalibration c;
    c.name = field<std::string>(curves[i], "name", where);
    c.a = field<double>(curves[i], "a", where);
    c.b = field<double>(curves[i], "b", where);
    c.c = field<double>(curves[i], "c", where);
    c.d = field<double>(curves[i], "d", where);
    c.valid_max_conductance_us = field<double>(curves[i], "valid_max_conductance_us", where);
    cal.curves.push_back(c);
  }
  const auto sensors = field<nlohmann::json>(root, "sensors", origin);
  if (!sensors.is_array()) fail(origin, "field 'sensors' must be an array");
  for (std::size_t i = 0; i < sensors.size(); ++i) {
    const std::string where = origin + ": sensors[" + std::to_string(i) + "]";
    if (field<int>(sensors[i], "id", where) != static_cast<int>(i + 1)) {
      fail(where, "field 'id' must run 1..N in order");
    }
    const auto curve_name = field<std::string>(sensors[i], "curve", where);
    int curve = -1;
    for (std::size_t k = 0; k < cal.curves.size(); ++k) {
      if (cal.curves[k].name == curve_name) curve = static_cast<int>(k);
    }
    if (curve < 0) fail(where, "unknown curve '" + curve_name + "'");
    cal.curve_of_sensor.push_back(curve);
    const auto gains = field<std::vector<double>>(sensors[i], "gains", where);
    if (gains.size() != cal.load_points_n.size()) {
      fail(where, "field 'gains' needs " + std::to_string(cal.load_points_n.size()) +
                      " values (one per load point)");
    }
    cal.gains.insert(cal.gains.end(), gains.begin(), gains.end());
  }
  cal.validate(origin);
  return cal;
}

std::string CalibrationSet::to_json_text() const {
  nlohmann::ordered_json root;
  root["format"] = "seat-calibration";
  root["version"] = kFormatVersion;
  root["id"] = id;
  root["mat"] = mat_name;
  if (!unit_serial.empty()) root["unit"] = unit_serial;
  root["load_points_n"] = load_points_n;
  root["curves"] = nlohmann::ordered_json::array();
  for (const CurveCalibration& c : curves) {
    root["curves"].push_back({{"name", c.name},
                              {"a", c.a},
                              {"b", c.b},
                              {"c", c.c},
                              {"d", c.d},
                              {"valid_max_conductance_us", c.valid_max_conductance_us}});
  }
  root["sensors"] = nlohmann::ordered_json::array();
  const std::size_t r = load_points_n.size();
  for (std::size_t i = 0; i < curve_of_sensor.size(); ++i) {
    std::vector<double> g(gains.begin() + static_cast<std::ptrdiff_t>(i * r),
                          gains.begin() + static_cast<std::ptrdiff_t>((i + 1) * r));
    root["sensors"].push_back({{"id", i + 1},
                               {"curve", curves[static_cast<std::size_t>(curve_of_sensor[i])].name},
                               {"gains", g}});
  }
  return root.dump(2) + "\n";
}

}  // namespace seat_agent
