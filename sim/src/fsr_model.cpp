#include "sim/fsr_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace sim {
namespace {

constexpr std::size_t kCurvePoints = 2048;
// The divider's near-linear range (thesis §4.2.2.1: 0 to 12.5 N): the linearity bow spans it.
constexpr double kLinearRangeN = 12.5;
constexpr double kLoadedForceN = 0.1;  // FSR 402's lowest rated force (Table 4-1)

}  // namespace

FsrArray::FsrArray(const mat::MatSpec& spec, FsrParams params, std::uint64_t seed)
    : active_area_m2_(spec.active_area_m2), params_(params), rng_(seed) {
  for (const auto& curve : spec.curves) {
    CurveTable table;
    table.max_conductance_us = curve.valid_max_conductance_us(spec.max_force_n);
    table.step_us = table.max_conductance_us / static_cast<double>(kCurvePoints - 1);
    table.force_n.resize(kCurvePoints);
    double previous = 0;
    for (std::size_t i = 0; i < kCurvePoints; ++i) {
      // Guard the table's monotonicity against round-off near the curve's maximum.
      previous = std::max(previous, curve.force_n(table.step_us * static_cast<double>(i)));
      table.force_n[i] = previous;
    }
    curves_.push_back(std::move(table));
  }
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (std::size_t i = 0; i < kN; ++i) {
    const auto& s = spec.sensors.at(i);
    gain_[i] = s.normalization_gain;
    curve_of_[i] = s.curve;
    linearity_[i] = params_.effects ? params_.linearity_error * unit(rng_) : 0.0;
    drift_factor_[i] = 1.0;
  }
}

double FsrArray::true_gain(int id, double /*force_n*/) const {
  // Deliberately load-independent: the thesis prints the gains at 1.57 N only (see the header).
  return gain_[static_cast<std::size_t>(id - 1)];
}

double FsrArray::inverse_curve_us(int curve, double force_n, bool& saturated) const {
  const CurveTable& t = curves_[static_cast<std::size_t>(curve)];
  saturated = false;
  if (force_n <= 0) return 0.0;
  const double end_force = t.force_n.back();
  if (force_n >= end_force) {
    // Past the curve's end the thesis clamps and flags; the polymer still conducts a little more
    // (Eq. 3-43's saturating form).
    saturated = true;
    const double excess = force_n - end_force;
    return t.max_conductance_us *
           (1.0 + params_.beyond_curve_rise * excess / (params_.beyond_curve_knee_n + excess));
  }
  const auto it = std::upper_bound(t.force_n.begin(), t.force_n.end(), force_n);
  const std::size_t hi = static_cast<std::size_t>(it - t.force_n.begin());
  const std::size_t lo = hi - 1;
  const double f0 = t.force_n[lo];
  const double f1 = t.force_n[hi];
  const double frac = f1 > f0 ? (force_n - f0) / (f1 - f0) : 0.0;
  return t.step_us * (static_cast<double>(lo) + frac);
}

double FsrArray::ideal_conductance_us(int id, double force_n) const {
  const std::size_t i = static_cast<std::size_t>(id - 1);
  const double capped =
      std::min(force_n, params_.saturation_pressure_kpa * 1000.0 * active_area_m2_);
  bool saturated = false;
  return inverse_curve_us(curve_of_[i], capped / gain_[i], saturated);
}

double FsrArray::curve_max_conductance_us(int id) const {
  return curves_[static_cast<std::size_t>(curve_of_[static_cast<std::size_t>(id - 1)])]
      .max_conductance_us;
}

void FsrArray::set_fault(int id, FsrFault fault, double drift_per_min) {
  const std::size_t i = static_cast<std::size_t>(id - 1);
  faults_[i] = fault;
  drift_per_min_[i] = fault == FsrFault::kDrifting ? drift_per_min : 0.0;
  if (fault == FsrFault::kNone) drift_factor_[i] = 1.0;
}

void FsrArray::step(double dt_s, const std::array<double, kN>& force_n) {
  std::normal_distribution<double> gauss(0.0, 1.0);
  const bool fx = params_.effects;
  const double wander_decay = std::exp(-dt_s / params_.repeatability_time_constant_s);
  const double wander_sigma = 0.5 * params_.repeatability;
  const double wander_kick =
      wander_sigma * std::sqrt(std::max(0.0, 1.0 - wander_decay * wander_decay));
  const double max_force = params_.saturation_pressure_kpa * 1000.0 * active_area_m2_;
  for (std::size_t i = 0; i < kN; ++i) {
    const double f = std::clamp(force_n[i], 0.0, max_force);
    if (fx) {
      // Hysteresis: a state between +1 (loading, reads low) and -1 (unloading, reads high).
      const double change = f - last_force_n_[i];
      if (change != 0) {
        const double target = change > 0 ? 1.0 : -1.0;
        const double swing = std::min(1.0, std::abs(change) / params_.hysteresis_swing_n);
        hysteresis_state_[i] += (target - hysteresis_state_[i]) * swing;
      }
      // Creep: conductance rises toward +creep under load, recovers when unloaded.
      const bool loaded = f >= kLoadedForceN;
      const double tau = params_.creep_time_constant_s * (loaded ? 1.0 : 0.25);
      const double creep_target = loaded ? params_.creep : 0.0;
      creep_[i] += (creep_target - creep_[i]) * (1.0 - std::exp(-dt_s / tau));
      wander_[i] = wander_[i] * wander_decay + wander_kick * gauss(rng_);
      noise_volts_[i] = params_.adc_noise_volts * gauss(rng_);
    }
    last_force_n_[i] = f;
    if (faults_[i] == FsrFault::kDrifting) {
      drift_factor_[i] = std::max(0.0, drift_factor_[i] * (1.0 + drift_per_min_[i] * dt_s / 60.0));
    }

    double effective = f / gain_[i];
    if (fx) {
      const double u = std::clamp(effective / kLinearRangeN, 0.0, 1.0);
      effective *= 1.0 + linearity_[i] * 4.0 * u * (1.0 - u);
      effective *= 1.0 - 0.5 * params_.hysteresis * hysteresis_state_[i];
      effective *= (1.0 + creep_[i]) * (1.0 + wander_[i]);
    }
    bool saturated = false;
    double g = inverse_curve_us(curve_of_[i], effective, saturated) * drift_factor_[i];
    saturated_[i] = saturated;
    switch (faults_[i]) {
      case FsrFault::kDead:
        g = 0.0;
        break;
      case FsrFault::kShorted:
        g = std::numeric_limits<double>::infinity();
        break;
      default:
        break;
    }
    conductance_us_[i] = g;
  }
}

}  // namespace sim
