// The power law in the divider's conductance ratio: a resistive cell read through a divider gives
// count = S G / (G + G_ref), so g = count / (S - count) is proportional to its conductance, and a
// piezoresistive cell's conductance grows as a power of the load: load = a g^b. In log-log form
// it is a line, fitted per cell and pulled toward the mat's own line as far as the cell's points
// are few or noisy (the posterior mode under a Gaussian prior: ridge toward the mat's parameters
// with the penalty sigma_cell^2 / tau^2).
#include <algorithm>
#include <cmath>
#include <vector>

#include "grid_cell_fits.hpp"

namespace seat_agent::grid_fit {
namespace {

constexpr double kMadToSd = 1.4826;         // MAD of a normal sample x this = its SD
constexpr double kTauFloorFraction = 0.1;   // tau^2 never below 10 % of the cells' own spread
constexpr double kNoisePriorDof = 2;        // weight of the pooled noise in a cell's variance
constexpr double kMinBeta = 1e-3;           // the law must rise with count
constexpr double kFallbackVariance = 1e-4;  // no residual to estimate from: trust the points

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t mid = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid), v.end());
  const double upper = v[mid];
  if (v.size() % 2 == 1) return upper;
  return 0.5 * (upper + *std::max_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(mid)));
}

double robust_variance(const std::vector<double>& v, double centre) {
  std::vector<double> dev;
  dev.reserve(v.size());
  for (double x : v) dev.push_back(std::abs(x - centre));
  const double sd = kMadToSd * median(dev);
  return sd * sd;
}

}  // namespace

double power_log_ratio(double count, double full_scale_counts) {
  return std::log(count / (full_scale_counts - count));
}

PowerOls ols_power_cell(std::span<const CellPoint> points, double full_scale_counts, double u0) {
  PowerOls fit;
  double su = 0, sy = 0;
  std::vector<double> u, y;
  for (const CellPoint& p : points) {
    if (!(p.load > 0) || !(p.count > 0)) continue;
    u.push_back(power_log_ratio(p.count, full_scale_counts) - u0);
    y.push_back(std::log(p.load));
    su += u.back(), sy += y.back();
  }
  fit.n = static_cast<int>(u.size());
  if (fit.n < 2) return fit;
  const double n = fit.n;
  fit.u_mean = su / n;
  double sxy = 0;
  for (std::size_t k = 0; k < u.size(); ++k) {
    fit.sxx += (u[k] - fit.u_mean) * (u[k] - fit.u_mean);
    sxy += (u[k] - fit.u_mean) * (y[k] - sy / n);
  }
  if (!(fit.sxx > 0)) return fit;
  fit.beta = sxy / fit.sxx;
  fit.alpha = sy / n - fit.beta * fit.u_mean;
  for (std::size_t k = 0; k < u.size(); ++k) {
    const double r = y[k] - fit.alpha - fit.beta * u[k];
    fit.rss += r * r;
  }
  fit.ok = true;
  return fit;
}

PowerPrior estimate_power_prior(std::span<const PowerOls> cells, double full_scale_counts,
                                double u0) {
  PowerPrior prior;
  prior.full_scale_counts = full_scale_counts;
  prior.u0 = u0;
  std::vector<double> alpha, beta, noise, var_alpha, var_beta;
  for (const PowerOls& c : cells) {
    if (!c.ok) continue;
    alpha.push_back(c.alpha);
    beta.push_back(c.beta);
    if (c.n > 2) {
      const double s2 = c.rss / (c.n - 2);
      noise.push_back(s2);
      var_alpha.push_back(s2 * (1.0 / c.n + c.u_mean * c.u_mean / c.sxx));
      var_beta.push_back(s2 / c.sxx);
    }
  }
  if (alpha.empty()) return prior;
  prior.alpha = median(alpha);
  prior.beta = median(beta);
  prior.noise2 = noise.empty() ? kFallbackVariance : median(noise);
  // The cells' estimates spread by their true spread plus their sampling noise; tau^2 is the
  // first, so the typical sampling variance comes off (never below a floor of the whole).
  auto tau2 = [](double spread, double sampling) {
    return std::max({spread - sampling, kTauFloorFraction * spread, 1e-12});
  };
  prior.tau2_alpha = tau2(robust_variance(alpha, prior.alpha), median(var_alpha));
  prior.tau2_beta = tau2(robust_variance(beta, prior.beta), median(var_beta));
  return prior;
}

CellCalibration fit_power_cell(std::span<const CellPoint> points, const PowerPrior& prior) {
  CellCalibration cell;
  double n = 0, su = 0, sy = 0, suu = 0, suy = 0;
  double count_min = 0, count_max = 0;
  bool first = true;
  for (const CellPoint& p : points) {
    count_min = first ? p.count : std::min(count_min, p.count);
    count_max = first ? p.count : std::max(count_max, p.count);
    first = false;
    if (!(p.load > 0) || !(p.count > 0)) continue;
    const double u = power_log_ratio(p.count, prior.full_scale_counts) - prior.u0;
    const double y = std::log(p.load);
    n += 1, su += u, sy += y, suu += u * u, suy += u * y;
  }
  if (n < 1) return cell;
  const PowerOls own = ols_power_cell(points, prior.full_scale_counts, prior.u0);
  const double dof = std::max(n - 2, 0.0);
  const double s2 = own.ok && dof > 0 ? own.rss / dof : prior.noise2;
  const double sigma2 = (dof * s2 + kNoisePriorDof * prior.noise2) / (dof + kNoisePriorDof);
  // Normal equations of sum (y - alpha - beta u)^2 / sigma^2 + prior terms.
  const double m11 = n / sigma2 + 1 / prior.tau2_alpha, m12 = su / sigma2;
  const double m22 = suu / sigma2 + 1 / prior.tau2_beta;
  const double r1 = sy / sigma2 + prior.alpha / prior.tau2_alpha;
  const double r2 = suy / sigma2 + prior.beta / prior.tau2_beta;
  const double det = m11 * m22 - m12 * m12;
  if (!(det > 0)) return cell;
  const double alpha = (r1 * m22 - r2 * m12) / det;
  const double beta = std::max((m11 * r2 - m12 * r1) / det, kMinBeta);
  cell.calibrated = true;
  cell.b = beta;
  cell.a = std::exp(alpha - beta * prior.u0);
  cell.count_min = count_min;
  cell.count_max = count_max;
  return cell;
}

}  // namespace seat_agent::grid_fit
