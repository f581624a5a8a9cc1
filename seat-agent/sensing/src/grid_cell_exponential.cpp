// The willowec pressure mat's calibration (github.com/willowec/pressure-mat at b92a0c9,
// GUI/modules/calibration.py): per cell, load = a exp(b count) + c by bounded least squares
// (scipy curve_fit, 'trf', p0 = (0.05, 0.05, 100), bounds a in [1e-5, 100], b in [1e-5, 10],
// c in [0, 500]). The model, criterion and bounds are the same here; the minimiser is not: for a
// given b the best (a, c) is a bounded linear least-squares problem solved exactly, and b is
// found by a log-spaced scan and a golden-section refinement, so the global minimum is found
// where curve_fit could stop in a local one.
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "grid_cell_fits.hpp"

namespace seat_agent::grid_fit {
namespace {

constexpr double kAMin = 1e-5, kAMax = 100, kBMin = 1e-5, kBMax = 10, kCMin = 0, kCMax = 500;
constexpr int kScanPoints = 48;
constexpr int kGoldenSteps = 40;
constexpr double kMaxExponent = 700;  // exp() of more overflows a double

struct Fit {
  double sse = std::numeric_limits<double>::infinity();
  double a_scaled = 0, c = 0;
};

// Best (a', c) within bounds for load = a' phi + c, phi = exp(b (count - count_max)) <= 1.
Fit fit_linear(std::span<const CellPoint> points, double b, double count_max) {
  if (b * count_max > kMaxExponent) return {};
  const double scale = std::exp(b * count_max);  // a = a' / scale
  const double a_lo = kAMin * scale, a_hi = kAMax * scale;
  double n = 0, sp = 0, sy = 0, spp = 0, spy = 0;
  std::vector<double> phi(points.size());
  for (std::size_t k = 0; k < points.size(); ++k) {
    phi[k] = std::exp(b * (points[k].count - count_max));
    n += 1, sp += phi[k], sy += points[k].load, spp += phi[k] * phi[k];
    spy += phi[k] * points[k].load;
  }
  auto sse = [&](double a, double c) {
    double s = 0;
    for (std::size_t k = 0; k < points.size(); ++k) {
      const double r = points[k].load - a * phi[k] - c;
      s += r * r;
    }
    return s;
  };
  Fit best;
  auto consider = [&](double a, double c) {
    if (a < a_lo || a > a_hi || c < kCMin || c > kCMax) return;
    const double s = sse(a, c);
    if (s < best.sse) best = {s, a, c};
  };
  const double var = spp - sp * sp / n;
  if (var > 0) {
    const double a = (spy - sp * sy / n) / var;
    consider(a, (sy - a * sp) / n);
  }
  // On an edge the other variable's best value is its 1-D optimum, clamped (convex problem).
  for (const double a : {a_lo, a_hi}) consider(a, std::clamp((sy - a * sp) / n, kCMin, kCMax));
  for (const double c : {kCMin, kCMax}) {
    consider(std::clamp((spy - c * sp) / spp, a_lo, a_hi), c);
  }
  return best;
}

}  // namespace

CellCalibration fit_exponential_cell(std::span<const CellPoint> points) {
  CellCalibration cell;
  if (points.size() < 2) return cell;
  double count_max = points[0].count, count_min = points[0].count;
  for (const CellPoint& p : points) {
    count_max = std::max(count_max, p.count);
    count_min = std::min(count_min, p.count);
  }
  const double log_lo = std::log(kBMin), log_hi = std::log(kBMax);
  auto at = [&](double log_b) { return fit_linear(points, std::exp(log_b), count_max).sse; };
  int best_i = 0;
  double best_sse = std::numeric_limits<double>::infinity();
  const double step = (log_hi - log_lo) / (kScanPoints - 1);
  for (int i = 0; i < kScanPoints; ++i) {
    const double s = at(log_lo + step * i);
    if (s < best_sse) best_sse = s, best_i = i;
  }
  double lo = log_lo + step * std::max(best_i - 1, 0);
  double hi = log_lo + step * std::min(best_i + 1, kScanPoints - 1);
  const double ratio = (std::sqrt(5.0) - 1) / 2;
  double x1 = hi - ratio * (hi - lo), x2 = lo + ratio * (hi - lo);
  double f1 = at(x1), f2 = at(x2);
  for (int i = 0; i < kGoldenSteps; ++i) {
    if (f1 <= f2) {
      hi = x2, x2 = x1, f2 = f1, x1 = hi - ratio * (hi - lo), f1 = at(x1);
    } else {
      lo = x1, x1 = x2, f1 = f2, x2 = lo + ratio * (hi - lo), f2 = at(x2);
    }
  }
  double log_b = f1 <= f2 ? x1 : x2;
  if (std::min(f1, f2) > best_sse) log_b = log_lo + step * best_i;
  const double b = std::exp(log_b);
  const Fit fit = fit_linear(points, b, count_max);
  if (!std::isfinite(fit.sse)) return cell;
  cell.calibrated = true;
  cell.a = fit.a_scaled * std::exp(-b * count_max);
  cell.b = b;
  cell.c = fit.c;
  cell.count_min = count_min;
  cell.count_max = count_max;
  return cell;
}

}  // namespace seat_agent::grid_fit
