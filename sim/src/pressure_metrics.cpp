#include "sim/pressure_metrics.hpp"

#include <algorithm>
#include <cmath>

namespace sim {

double brd_percent(std::span<const double> pressure_kpa, double active_threshold_kpa) {
  return pressure_metrics(pressure_kpa, 0.0, active_threshold_kpa).brd_percent;
}

PressureMetrics pressure_metrics(std::span<const double> pressure_kpa, double element_area_m2,
                                 double active_threshold_kpa) {
  PressureMetrics m;
  double sum = 0;
  for (const double p : pressure_kpa) {
    m.peak_kpa = std::max(m.peak_kpa, p);
    if (p >= active_threshold_kpa) {
      ++m.active_elements;
      sum += p;
    }
  }
  if (m.active_elements == 0) return m;
  const double n = m.active_elements;
  m.mean_kpa = sum / n;
  double squares = 0;
  for (const double p : pressure_kpa) {
    if (p >= active_threshold_kpa) squares += (p - m.mean_kpa) * (p - m.mean_kpa);
  }
  m.sd_kpa = std::sqrt(squares / n);
  m.brd_percent = squares / (4.0 * n * m.mean_kpa * m.mean_kpa) * 100.0;
  m.contact_area_m2 = n * element_area_m2;
  return m;
}

}  // namespace sim
