// The lumbar pneumatics: DC compressor (flow against volts and back pressure), the inlet manifold,
// five solenoid valves (inlet, fill 1/2, vent 1/2; thesis Table 4-7), two half-ellipsoid
// air-springs (thesis §5.1.1: a = 11 cm, b = 2a, height c up to 3 cm) holding gas by the ideal gas
// law at the current cabin pressure, and a small leak. Air-spring 1 is the lower one.
//
// The heights c are set from outside (the contact solve balances the gas against the body); this
// class moves gas between compressor, manifold, air-springs and cabin over a time step.
//
//   sim::Pneumatics air({}, /*cabin_kpa=*/101.325);
//   air.step(0.04, firmware_bridge::kValveInlet | kValveFill1 | kValveFill2, 15.0, 101.325);
//   double g = air.gauge_kpa(0, 101.325);    // air-spring 1
//   air.set_height_m(0, c);                   // after the contact solve
#pragma once

#include <array>
#include <cstdint>

namespace sim {

inline constexpr double kGasConstant = 8.314462618;  // J / (mol K)

struct PneumaticParams {
  double temperature_k = 295.15;
  // Air-spring geometry (thesis §5.1.1). The volume of a half-ellipsoid dome of height c is
  // 2/3 pi a b c (the thesis's Eq. 5-1 writes the full ellipsoid's 4/3 pi a b c).
  double semi_axis_along_m = 0.11;   // a, along the spine
  double semi_axis_across_m = 0.22;  // b = 2a
  double max_height_m = 0.03;
  double dead_volume_m3 = 40e-6;  // flat air-spring plus its hose
  // Membrane: pressure an unloaded air-spring needs to stand at height c,
  // p = p_open (1 - exp(-c / c_open)) + k x^2 / (1 - x^2), x = c / c_max: the elastomer first
  // resists being stretched off flat, then is slack, then stiffens as it becomes taut.
  double membrane_open_kpa = 1.5;
  double membrane_open_height_m = 0.002;
  double membrane_kpa = 0.5;
  double manifold_volume_m3 = 30e-6;
  // Compressor: free flow (at cabin conditions) rises linearly from the start voltage to full
  // volts; the flow falls linearly with back pressure to zero at the stall pressure, which scales
  // with volts.
  double compressor_free_flow_m3_per_s = 12.0e-3 / 60.0;  // 12 L/min at 15 V
  double compressor_start_volts = 3.0;
  double compressor_full_volts = 15.0;
  double compressor_stall_kpa = 40.0;  // at full volts
  // Valve conductances (mol/s per Pa, laminar): at 2 kPa across, a fill valve passes ~12 L/min
  // and a vent ~18 L/min, so the compressor, not the valves, sets the fill rate.
  double inlet_conductance = 2e-6;
  double fill_conductance = 2e-6;
  double vent_conductance = 3e-6;
  // Small leak of each air-spring to the cabin: time constant of ~50 min at 1.5 L.
  double leak_conductance = 2e-10;
};

class Pneumatics {
 public:
  Pneumatics(PneumaticParams params, double cabin_kpa);

  // Moves gas for dt_s with the air-spring volumes held at their current heights. Sub-steps of at
  // most 0.5 ms (the manifold's time constant is ~2 ms).
  void step(double dt_s, std::uint8_t valves, double compressor_volts, double cabin_kpa);

  const PneumaticParams& params() const { return params_; }
  double volume_m3(int spring) const { return volume_at_m3(height_m_[spring]); }
  double volume_at_m3(double height_m) const;
  double dvolume_dheight_m2() const;  // 2/3 pi a b
  double height_m(int spring) const { return height_m_[spring]; }
  void set_height_m(int spring, double height_m) { height_m_[spring] = height_m; }
  double moles(int spring) const { return moles_[spring]; }
  // Absolute gas pressure if the air-spring stood at height_m.
  double absolute_pa_at(int spring, double height_m) const;
  double gauge_kpa(int spring, double cabin_kpa) const;
  double inlet_gauge_kpa(double cabin_kpa) const;
  double membrane_kpa_at(double height_m) const;
  double membrane_dkpa_dheight(double height_m) const;
  double compressor_flow_mol_s() const { return compressor_flow_mol_s_; }

  // Sets air-spring gas so it reads gauge_kpa at its current height (tests, --air-spring-kpa).
  void set_gauge_kpa(int spring, double gauge_kpa, double cabin_kpa);
  // Leak to the cabin with this time constant at 1 L (0: back to the normal small leak).
  void set_leak_time_constant_s(int spring, double tau_s);

 private:
  PneumaticParams params_;
  std::array<double, 2> moles_{};
  std::array<double, 2> height_m_{};
  std::array<double, 2> leak_conductance_{};
  double manifold_moles_ = 0;
  double compressor_flow_mol_s_ = 0;
};

}  // namespace sim
