#include "sensing/pressure_map.hpp"

#include <limits>

namespace seat_agent {

PressureMap make_pressure_map(const mat::MatSpec& spec) {
  PressureMap map;
  const std::size_t n = spec.sensor_count();
  map.rows = spec.rows;
  map.cols = spec.cols;
  map.force_n.assign(n, 0.0);
  map.pressure_kpa.assign(n, 0.0);
  map.flags.assign(n, 0);
  map.grid_sensor.assign(static_cast<std::size_t>(spec.rows * spec.cols), -1);
  for (std::size_t i = 0; i < n; ++i) {
    const mat::SensorSpec& s = spec.sensors[i];
    map.grid_sensor[static_cast<std::size_t>(s.row * spec.cols + s.col)] = static_cast<int>(i);
  }
  return map;
}

void set_pressures(const mat::MatSpec& spec, std::span<const double> pressure_kpa, double t_ms,
                   PressureMap& map) {
  map.t_ms = t_ms;
  map.status =
      pressure_kpa.size() < map.pressure_kpa.size() ? FrameStatus::kSizeMismatch : FrameStatus::kOk;
  map.excluded_count = map.saturated_count = map.creep_held_count = 0;
  for (std::size_t i = 0; i < map.pressure_kpa.size(); ++i) {
    const double p =
        i < pressure_kpa.size() ? pressure_kpa[i] : std::numeric_limits<double>::quiet_NaN();
    if (!(p >= 0.0)) {
      map.flags[i] = kFlagNoReading;
      map.pressure_kpa[i] = map.force_n[i] = std::numeric_limits<double>::quiet_NaN();
      ++map.excluded_count;
      continue;
    }
    map.flags[i] = 0;
    map.pressure_kpa[i] = p;
    map.force_n[i] = p * 1e3 * spec.active_area_m2;
  }
}

}  // namespace seat_agent
