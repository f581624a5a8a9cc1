// The per-cell fits behind fit_grid_calibration, one method per source file. Internal to
// seat_grid_calibration. Points are a cell's unsaturated (count, load) pairs.
#pragma once

#include <span>
#include <vector>

#include "sensing/grid_calibration.hpp"

namespace seat_agent::grid_fit {

struct CellPoint {
  double count = 0, load = 0;
};

// Isotonic regression of count on load (pool-adjacent-violators, equal loads merged first), then
// PCHIP through the pooled (count, load) knots: monotone by construction. grid_cell_monotone.cpp.
CellCalibration fit_monotone_cell(std::span<const CellPoint> points);

// The willowec mat's own fit, load = a exp(b count) + c with its bounds, by least squares: for
// each b the best bounded (a, c) is exact, b is searched. grid_cell_exponential.cpp.
CellCalibration fit_exponential_cell(std::span<const CellPoint> points);

// Power law in the divider's conductance ratio, log load = alpha + beta (log g - u0), g = count /
// (full scale - count), fitted per cell by least squares (OLS) or as the posterior mode under a
// Gaussian prior centred on the mat's curve (shrunk). grid_cell_power.cpp.
struct PowerOls {
  bool ok = false;
  int n = 0;                   // points with load > 0
  double alpha = 0, beta = 0;  // in centred form
  double rss = 0;              // residual sum of squares in log load
  double u_mean = 0, sxx = 0;  // of the centred log g
};
struct PowerPrior {
  double full_scale_counts = 0;
  double u0 = 0;                         // centring of log g (the mat's mean)
  double alpha = 0, beta = 0;            // the mat's curve
  double tau2_alpha = 1, tau2_beta = 1;  // spread of the cells' curves around it
  double noise2 = 0;                     // pooled residual variance (log load)^2
};
double power_log_ratio(double count, double full_scale_counts);
PowerOls ols_power_cell(std::span<const CellPoint> points, double full_scale_counts, double u0);
// The prior from every cell's OLS fit: medians for the centre, robust spreads less the sampling
// variance for tau^2, the median residual variance for the noise.
PowerPrior estimate_power_prior(std::span<const PowerOls> cells, double full_scale_counts,
                                double u0);
CellCalibration fit_power_cell(std::span<const CellPoint> points, const PowerPrior& prior);

}  // namespace seat_agent::grid_fit
