#include "sensing/sensing_config.hpp"

#include <cmath>
#include <stdexcept>

namespace seat_agent {
namespace {

void require(bool ok, const std::string& origin, const char* field, const char* what) {
  if (!ok) throw std::invalid_argument(origin + ": field '" + field + "' " + what);
}

}  // namespace

void SensingConfig::validate(const std::string& origin) const {
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0; };
  auto finite_nonneg = [](double v) { return std::isfinite(v) && v >= 0; };
  require(finite_pos(creep.threshold_v_per_s), origin, "creep.threshold_v_per_s", "must be > 0");
  require(finite_nonneg(creep.window_ms), origin, "creep.window_ms", "must be >= 0");
  require(finite_pos(creep.max_gap_ms), origin, "creep.max_gap_ms", "must be > 0");
  require(finite_pos(saturation.saturation_pressure_kpa), origin,
          "saturation.saturation_pressure_kpa", "must be > 0");
  for (const double b : hysteresis.b_n) {
    require(std::isfinite(b), origin, "hysteresis.b_n", "must be finite");
  }
  require(finite_pos(faults.shorted_conductance_us), origin, "faults.shorted_conductance_us",
          "must be > 0");
  require(finite_nonneg(faults.open_conductance_us), origin, "faults.open_conductance_us",
          "must be >= 0");
  require(faults.loaded_conductance_us > faults.open_conductance_us, origin,
          "faults.loaded_conductance_us", "must be above open_conductance_us");
  require(faults.dead_min_loaded_neighbours >= 1 && faults.dead_min_loaded_neighbours <= 8, origin,
          "faults.dead_min_loaded_neighbours", "must be 1..8");
  require(finite_nonneg(faults.dead_min_ms), origin, "faults.dead_min_ms", "must be >= 0");
  require(faults.stuck_min_frames >= 2, origin, "faults.stuck_min_frames", "must be >= 2");
  require(finite_nonneg(faults.stuck_min_neighbour_activity_v), origin,
          "faults.stuck_min_neighbour_activity_v", "must be >= 0");
  require(finite_nonneg(metrics.active_threshold_kpa), origin, "metrics.active_threshold_kpa",
          "must be >= 0");
  require(metrics.ppi_radius >= 0 && metrics.ppi_radius <= 8, origin, "metrics.ppi_radius",
          "must be 0..8");
}

}  // namespace seat_agent
