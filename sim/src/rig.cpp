#include "sim/rig.hpp"

#include <algorithm>
#include <cmath>
#include <random>

#include "firmware_bridge/electrical.hpp"

namespace sim {

namespace fb = firmware_bridge;

mat::MatSpec make_mat_unit(const mat::MatSpec& base, double gain_spread, std::uint64_t seed) {
  mat::MatSpec unit = base;
  if (gain_spread <= 0) return unit;
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> gauss(0.0, 1.0);
  for (mat::SensorSpec& s : unit.sensors) {
    s.normalization_gain *= std::exp(gain_spread * std::clamp(gauss(rng), -3.0, 3.0));
  }
  unit.name = base.name;  // same design: calibration files stay compatible
  return unit;
}

CalibrationRig::CalibrationRig(const mat::MatSpec& spec, FsrParams fsr, std::uint64_t seed,
                               RigParams params)
    : spec_(spec),
      owned_(std::make_unique<FsrArray>(spec, fsr, seed)),
      fsrs_(owned_.get()),
      params_(params) {
  frame_.protocol = fb::Protocol::kV1;
}

CalibrationRig::CalibrationRig(const mat::MatSpec& spec, FsrArray& fsrs, RigParams params)
    : spec_(spec), fsrs_(&fsrs), params_(params) {
  frame_.protocol = fb::Protocol::kV1;
}

void CalibrationRig::set_uniform_load(double force_n) {
  target_.fill(0.0);
  for (std::size_t i = 0; i < std::min(kN, spec_.sensor_count()); ++i) {
    target_[i] = std::max(0.0, force_n);
  }
}

void CalibrationRig::set_sensor_load(int id, double force_n) {
  target_.fill(0.0);
  if (id < 1 || static_cast<std::size_t>(id) > spec_.sensor_count()) return;
  const double f = std::max(0.0, force_n);
  target_[static_cast<std::size_t>(id - 1)] = f;
  if (params_.neighbour_spill_fraction > 0) {
    const mat::SensorSpec& s = spec_.sensor(id);
    for (int dr = -1; dr <= 1; ++dr) {
      for (int dc = -1; dc <= 1; ++dc) {
        if (dr == 0 && dc == 0) continue;
        const int n = spec_.sensor_id_at(s.row + dr, s.col + dc);
        if (n > 0) target_[static_cast<std::size_t>(n - 1)] = f * params_.neighbour_spill_fraction;
      }
    }
  }
}

void CalibrationRig::release() { target_.fill(0.0); }

const fb::BoardFrame& CalibrationRig::step(double dt_s) {
  const double max_step = params_.ramp_n_per_s * dt_s;
  for (std::size_t i = 0; i < kN; ++i) {
    const double d = target_[i] - force_[i];
    force_[i] += std::clamp(d, -max_step, max_step);
  }
  fsrs_->step(dt_s, force_);
  time_s_ += dt_s;
  constexpr double kCountsPerVolt = fb::kAdcFullScale / fb::kAdcReferenceVolts;
  std::array<std::uint16_t, kN> adc{};
  for (int id = 1; id <= static_cast<int>(kN); ++id) {
    const double g = fsrs_->conductance_us(id);
    int counts = fb::adc_from_conductance_us(g);
    if (g > 0 && std::isfinite(g)) {
      counts += static_cast<int>(std::lround(fsrs_->adc_noise_volts(id) * kCountsPerVolt));
      counts = std::clamp(counts, 0, static_cast<int>(fb::kAdcFullScale));
    }
    const auto i = static_cast<std::size_t>(id - 1);
    adc[i] = static_cast<std::uint16_t>(counts);
    frame_.conductance_us[i] = static_cast<float>(fb::conductance_us_from_adc(adc[i]));
  }
  frame_.fsr_adc = adc;
  frame_.seq = seq_++;
  frame_.board_time_ms = static_cast<std::uint32_t>(std::lround(time_s_ * 1000.0));
  return frame_;
}

}  // namespace sim
