#include "sim/pneumatics.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "firmware_bridge/board_frame.hpp"

namespace sim {
namespace fb = firmware_bridge;
namespace {
// Explicit Euler is stable below twice the smallest time constant (manifold, ~2 ms).
constexpr double kSubstepS = 0.5e-3;
}  // namespace

Pneumatics::Pneumatics(PneumaticParams params, double cabin_kpa) : params_(params) {
  const double rt = kGasConstant * params_.temperature_k;
  for (int k = 0; k < 2; ++k) {
    moles_[k] = cabin_kpa * 1000.0 * volume_at_m3(0.0) / rt;
    leak_conductance_[k] = params_.leak_conductance;
  }
  manifold_moles_ = cabin_kpa * 1000.0 * params_.manifold_volume_m3 / rt;
}

double Pneumatics::dvolume_dheight_m2() const {
  return 2.0 / 3.0 * std::numbers::pi * params_.semi_axis_along_m * params_.semi_axis_across_m;
}

double Pneumatics::volume_at_m3(double height_m) const {
  return params_.dead_volume_m3 + dvolume_dheight_m2() * std::max(0.0, height_m);
}

double Pneumatics::absolute_pa_at(int spring, double height_m) const {
  return moles_[spring] * kGasConstant * params_.temperature_k / volume_at_m3(height_m);
}

double Pneumatics::gauge_kpa(int spring, double cabin_kpa) const {
  return absolute_pa_at(spring, height_m_[spring]) / 1000.0 - cabin_kpa;
}

double Pneumatics::inlet_gauge_kpa(double cabin_kpa) const {
  return manifold_moles_ * kGasConstant * params_.temperature_k / params_.manifold_volume_m3 /
             1000.0 -
         cabin_kpa;
}

double Pneumatics::membrane_kpa_at(double height_m) const {
  const double x = std::clamp(height_m / params_.max_height_m, 0.0, 0.999);
  const double c = std::max(0.0, height_m);
  return params_.membrane_open_kpa * (1.0 - std::exp(-c / params_.membrane_open_height_m)) +
         params_.membrane_kpa * x * x / (1.0 - x * x);
}

double Pneumatics::membrane_dkpa_dheight(double height_m) const {
  const double x = std::clamp(height_m / params_.max_height_m, 0.0, 0.999);
  const double d = 1.0 - x * x;
  const double c = std::max(0.0, height_m);
  return params_.membrane_open_kpa / params_.membrane_open_height_m *
             std::exp(-c / params_.membrane_open_height_m) +
         params_.membrane_kpa * 2.0 * x / (d * d) / params_.max_height_m;
}

void Pneumatics::set_gauge_kpa(int spring, double gauge_kpa, double cabin_kpa) {
  moles_[spring] =
      (cabin_kpa + gauge_kpa) * 1000.0 * volume_m3(spring) / (kGasConstant * params_.temperature_k);
}

void Pneumatics::set_leak_time_constant_s(int spring, double tau_s) {
  // tau = V / (R T C) for a 1 L air-spring.
  leak_conductance_[spring] =
      tau_s > 0 ? 1e-3 / (kGasConstant * params_.temperature_k * tau_s) : params_.leak_conductance;
}

void Pneumatics::step(double dt_s, std::uint8_t valves, double compressor_volts, double cabin_kpa) {
  if (dt_s <= 0) return;
  const double rt = kGasConstant * params_.temperature_k;
  const double cabin_pa = cabin_kpa * 1000.0;
  const int substeps = std::max(1, static_cast<int>(std::ceil(dt_s / kSubstepS)));
  const double h = dt_s / substeps;
  const bool inlet = (valves & fb::kValveInlet) != 0;
  const std::array<bool, 2> fill{(valves & fb::kValveFill1) != 0, (valves & fb::kValveFill2) != 0};
  const std::array<bool, 2> vent{(valves & fb::kValveVent1) != 0, (valves & fb::kValveVent2) != 0};
  const double volts = std::clamp(compressor_volts, 0.0, params_.compressor_full_volts);
  const double drive =
      std::clamp((volts - params_.compressor_start_volts) /
                     (params_.compressor_full_volts - params_.compressor_start_volts),
                 0.0, 1.0);
  const double stall_pa =
      params_.compressor_stall_kpa * 1000.0 * volts / params_.compressor_full_volts;
  const std::array<double, 2> volume{volume_m3(0), volume_m3(1)};
  double mean_flow = 0;
  for (int s = 0; s < substeps; ++s) {
    const double manifold_pa = manifold_moles_ * rt / params_.manifold_volume_m3;
    // The compressor pushes only when the inlet valve lets it into the manifold.
    double compressor = 0;
    if (inlet && drive > 0 && stall_pa > 0) {
      const double back = std::max(0.0, manifold_pa - cabin_pa);
      compressor = cabin_pa * params_.compressor_free_flow_m3_per_s * drive / rt *
                   std::max(0.0, 1.0 - back / stall_pa);
    }
    double manifold_in = compressor;
    std::array<double, 2> spring_in{};
    for (int k = 0; k < 2; ++k) {
      const double spring_pa = moles_[k] * rt / volume[k];
      if (fill[k]) {
        const double q = params_.fill_conductance * (manifold_pa - spring_pa);
        manifold_in -= q;
        spring_in[k] += q;
      }
      const double out_conductance =
          (vent[k] ? params_.vent_conductance : 0.0) + leak_conductance_[k];
      spring_in[k] -= out_conductance * (spring_pa - cabin_pa);
    }
    manifold_moles_ = std::max(0.0, manifold_moles_ + h * manifold_in);
    for (int k = 0; k < 2; ++k) moles_[k] = std::max(0.0, moles_[k] + h * spring_in[k]);
    mean_flow += compressor / substeps;
  }
  compressor_flow_mol_s_ = mean_flow;
}

}  // namespace sim
