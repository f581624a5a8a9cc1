// Piecewise cubic Hermite interpolation (Fritsch-Carlson, as MATLAB's pchip): the interpolant
// thesis §4.2.1 recommends for normalization gains over r load points. It never overshoots the
// data, so gains stay between the measured ones; outside the nodes it holds the end values.
//
//   std::vector<double> x{1.0, 5.0, 10.0}, y{0.9, 1.0, 1.2};
//   std::vector<double> slope(x.size());
//   seat_agent::pchip_slopes(x, y, slope);                 // once, at construction
//   double n = seat_agent::pchip_eval(x, y, slope, 7.5);   // per frame: no allocation
#pragma once

#include <cstddef>
#include <span>

namespace seat_agent {

// Fills slope[k] (dy/dx at node k). x strictly increasing; all spans the same size >= 1.
void pchip_slopes(std::span<const double> x, std::span<const double> y, std::span<double> slope);

// Value at t; constant extrapolation outside [x.front(), x.back()]. derivative (optional) gets
// dy/dx at t (0 outside the nodes).
double pchip_eval(std::span<const double> x, std::span<const double> y,
                  std::span<const double> slope, double t, double* derivative = nullptr);

}  // namespace seat_agent
