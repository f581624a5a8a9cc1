// The reference implementation of the thesis's pressure-map figures, used on the simulator's true
// map: BRD% (thesis Eq. 3-37), peak, mean and standard deviation over the active elements, and the
// contact area A_c = e_a A_e (Eq. 3-23, 3-24). The sensing pipeline has its own implementation;
// tests compare the two.
//
//   sim::PressureMetrics m = sim::pressure_metrics(pressures_kpa, spec.element_area_m2());
//   m.brd_percent;  m.peak_kpa;  m.active_elements;
#pragma once

#include <span>

namespace sim {

// An element is active when its pressure is at least what the FSR 402's lowest rated force
// (0.1 N, thesis Table 4-1) makes on its active area (1.69e-4 m^2): 0.59 kPa.
inline constexpr double kActiveThresholdKpa = 0.1 / 1.69e-4 / 1000.0;

struct PressureMetrics {
  int active_elements = 0;  // e_a
  double brd_percent = 0;   // Eq. 3-37; 0 when nothing is active
  double peak_kpa = 0;      // over all elements
  double mean_kpa = 0;      // over the active elements
  double sd_kpa = 0;        // population standard deviation over the active elements
  double contact_area_m2 = 0;
};

// BRD% = sum over active elements (p - p_mean)^2 / (4 e_a p_mean^2) x 100 %.
double brd_percent(std::span<const double> pressure_kpa,
                   double active_threshold_kpa = kActiveThresholdKpa);

PressureMetrics pressure_metrics(std::span<const double> pressure_kpa, double element_area_m2,
                                 double active_threshold_kpa = kActiveThresholdKpa);

}  // namespace sim
