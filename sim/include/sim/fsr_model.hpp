// The 72 FSR 402 sensors as the board sees them: each sensor's conductance from the force on its
// active area through the inverse of its assigned calibration curve (thesis Table 4-4, assignment
// Table 4-5), scaled by its sensitivity (normalization gain, Table A-0-1: a sensor with gain N
// reads the conductance its curve gives for f / N), with linearity error, hysteresis, creep and
// repeatability noise at the magnitudes of Table A-0-2, saturation beyond the curve's range, and
// faults (dead, shorted, drifting). Pure: fed by forces and time steps, noise from the seed.
//
//   sim::FsrArray fsrs(mat::MatSpec::thesis(), {}, /*seed=*/7);
//   fsrs.step(0.04, forces_n);                  // by sensor ID - 1
//   double g = fsrs.conductance_us(id);         // what the divider sees
//   double n = fsrs.true_gain(id, force_n);     // N_i(f) for tests
#pragma once

#include <array>
#include <cstdint>
#include <random>
#include <vector>

#include "firmware_bridge/board_frame.hpp"
#include "mat/mat_spec.hpp"

namespace sim {

struct FsrParams {
  bool effects = true;                   // false: ideal sensors (inverse curve and gain only)
  double linearity_error = 0.07;         // Table A-0-2: per-sensor bow, uniform in +-7 %
  double hysteresis = 0.08;              // Table A-0-2: loading vs unloading band, 8 %
  double hysteresis_swing_n = 0.3;       // force change that swings loading <-> unloading
  double creep = 0.04;                   // Table A-0-2 time drift: +4 % under steady load
  double creep_time_constant_s = 120.0;  // approach under load; recovery is 4x faster
  double repeatability = 0.021;          // Table A-0-2: +-2 sigma of a slow multiplicative wander
  double repeatability_time_constant_s = 2.0;
  double adc_noise_volts = 0.002;          // white noise on the divider output, per frame
  double saturation_pressure_kpa = 689.0;  // Table 4-1: above this the polymer stops responding
  double beyond_curve_rise = 0.10;  // conductance creeps up at most 10 % past the curve's end
  double beyond_curve_knee_n = 10.0;
};

enum class FsrFault : std::uint8_t { kNone, kDead, kShorted, kDrifting };

class FsrArray {
 public:
  FsrArray(const mat::MatSpec& spec, FsrParams params, std::uint64_t seed);

  // Advances the sensors' internal states with the true force on each active area.
  void step(double dt_s, const std::array<double, firmware_bridge::kFsrCount>& force_n);

  // Conductance (uS) the divider sees now; 0 open, +infinity shorted.
  double conductance_us(int id) const { return conductance_us_[static_cast<std::size_t>(id - 1)]; }
  // Frame noise on the divider output (V), drawn per step.
  double adc_noise_volts(int id) const { return noise_volts_[static_cast<std::size_t>(id - 1)]; }
  // True if the force is beyond what the sensor's curve covers (reading clamped / saturating).
  bool saturated(int id) const { return saturated_[static_cast<std::size_t>(id - 1)]; }
  // The sensitivity gain N_i(f): constant, Table A-0-1's value at 1.57 N (the thesis gives no
  // other load points).
  double true_gain(int id, double force_n) const;
  // The conductance an ideal sensor of this gain and curve gives for a force (no dynamics).
  double ideal_conductance_us(int id, double force_n) const;
  // The end of the assigned curve's valid range (uS) and the force there (N, before the gain).
  double curve_max_conductance_us(int id) const;

  void set_fault(int id, FsrFault fault, double drift_per_min = 0.0);
  FsrFault fault(int id) const { return faults_[static_cast<std::size_t>(id - 1)]; }

 private:
  struct CurveTable {
    std::vector<double> force_n;  // increasing, on a uniform conductance grid
    double max_conductance_us = 0;
    double step_us = 0;
  };
  double inverse_curve_us(int curve, double force_n, bool& saturated) const;

  static constexpr std::size_t kN = firmware_bridge::kFsrCount;
  std::array<double, kN> gain_{};
  std::array<int, kN> curve_of_{};
  double active_area_m2_ = 0;
  FsrParams params_;
  std::mt19937_64 rng_;
  std::vector<CurveTable> curves_;
  std::array<double, kN> linearity_{};
  std::array<double, kN> hysteresis_state_{};
  std::array<double, kN> last_force_n_{};
  std::array<double, kN> creep_{};
  std::array<double, kN> wander_{};
  std::array<double, kN> drift_factor_{};
  std::array<double, kN> drift_per_min_{};
  std::array<FsrFault, kN> faults_{};
  std::array<double, kN> conductance_us_{};
  std::array<double, kN> noise_volts_{};
  std::array<bool, kN> saturated_{};
};

}  // namespace sim
