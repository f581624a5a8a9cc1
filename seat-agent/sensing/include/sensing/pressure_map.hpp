// One calibrated pressure map: per sensor (by ID - 1) force, pressure and flags, plus a grid view
// (row 0 = bottom, lumbar end). The pipeline fills it in place every frame.
//
//   const seat_agent::PressureMap& map = pipeline.process(frame, t_ms);
//   if (map.valid(id - 1)) use(map.pressure_kpa[id - 1]);
//   double p = map.grid_kpa(row, col);     // NaN where no sensor or excluded
//   seat_agent::PressureMap m = seat_agent::make_pressure_map(spec);   // for pressure-only data
//   seat_agent::set_pressures(spec, pressures_kpa, t_ms, m);
#pragma once

#include <cmath>
#include <cstdint>
#include <span>
#include <vector>

#include "mat/mat_spec.hpp"

namespace seat_agent {

enum SensorFlag : std::uint8_t {
  kFlagSaturated = 1u << 0,  // clamped at the curve's valid end, or beyond 0.689 MPa
  kFlagDead = 1u << 1,       // excluded: open while neighbours are loaded
  kFlagShorted = 1u << 2,    // excluded: full-scale reading
  kFlagStuck = 1u << 3,      // excluded: identical reading while neighbours move
  kFlagCreepHeld = 1u << 4,  // Eq. 3-40: previous value kept
  kFlagNoReading = 1u << 5,  // excluded: NaN / negative input
};
inline constexpr std::uint8_t kExcludedFlags =
    kFlagDead | kFlagShorted | kFlagStuck | kFlagNoReading;

enum class FrameStatus : std::uint8_t {
  kOk,
  kTimeReset,     // t_ms did not increase, or a gap beyond creep.max_gap_ms: history restarted
  kSizeMismatch,  // input has fewer values than the mat has sensors: map left all excluded
};

struct PressureMap {
  double t_ms = 0;  // the frame's timestamp in ms (caller's monotonic clock)
  FrameStatus status = FrameStatus::kOk;
  int rows = 0, cols = 0;
  std::vector<double> force_n;       // by sensor ID - 1; NaN if excluded
  std::vector<double> pressure_kpa;  // by sensor ID - 1; NaN if excluded
  std::vector<std::uint8_t> flags;   // SensorFlag bits
  std::vector<int> grid_sensor;      // row * cols + col -> sensor index, -1 where none
  int excluded_count = 0, saturated_count = 0, creep_held_count = 0;

  bool valid(std::size_t sensor_index) const { return (flags[sensor_index] & kExcludedFlags) == 0; }
  double grid_kpa(int row, int col) const {
    const int s = grid_sensor[static_cast<std::size_t>(row * cols + col)];
    return s < 0 ? std::nan("") : pressure_kpa[static_cast<std::size_t>(s)];
  }
};

// An empty map sized for the mat (grid view built), all sensors valid at 0 kPa.
PressureMap make_pressure_map(const mat::MatSpec& spec);
// Fills a map from pressures already in kPa (CSV data from other mats: no electrical stages).
// force = p A_a; NaN or negative pressures are flagged kFlagNoReading (excluded).
void set_pressures(const mat::MatSpec& spec, std::span<const double> pressure_kpa, double t_ms,
                   PressureMap& map);

}  // namespace seat_agent
