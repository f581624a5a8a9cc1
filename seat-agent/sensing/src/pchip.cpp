#include "sensing/pchip.hpp"

#include <algorithm>
#include <cmath>

namespace seat_agent {

void pchip_slopes(std::span<const double> x, std::span<const double> y, std::span<double> slope) {
  const std::size_t n = x.size();
  if (n == 0) return;
  if (n == 1) {
    slope[0] = 0.0;
    return;
  }
  auto h = [&](std::size_t k) { return x[k + 1] - x[k]; };
  auto delta = [&](std::size_t k) { return (y[k + 1] - y[k]) / h(k); };
  if (n == 2) {
    slope[0] = slope[1] = delta(0);
    return;
  }
  // Interior: weighted harmonic mean of the neighbouring secants, 0 at a local extremum.
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double d0 = delta(k - 1), d1 = delta(k);
    if (d0 * d1 <= 0.0) {
      slope[k] = 0.0;
    } else {
      const double w1 = 2.0 * h(k) + h(k - 1), w2 = h(k) + 2.0 * h(k - 1);
      slope[k] = (w1 + w2) / (w1 / d0 + w2 / d1);
    }
  }
  // Ends: non-centred three-point formula, kept shape-preserving.
  auto end_slope = [](double h0, double h1, double d0, double d1) {
    double s = ((2.0 * h0 + h1) * d0 - h0 * d1) / (h0 + h1);
    if (s * d0 <= 0.0) {
      s = 0.0;
    } else if (d0 * d1 <= 0.0 && std::abs(s) > std::abs(3.0 * d0)) {
      s = 3.0 * d0;
    }
    return s;
  };
  slope[0] = end_slope(h(0), h(1), delta(0), delta(1));
  slope[n - 1] = end_slope(h(n - 2), h(n - 3), delta(n - 2), delta(n - 3));
}

double pchip_eval(std::span<const double> x, std::span<const double> y,
                  std::span<const double> slope, double t, double* derivative) {
  const std::size_t n = x.size();
  if (derivative) *derivative = 0.0;
  if (n == 1 || t <= x[0]) return y[0];
  if (t >= x[n - 1]) return y[n - 1];
  // First node > t; the interval is [k, k + 1].
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), t) - x.begin()) - 1;
  const double hk = x[k + 1] - x[k];
  const double s = (t - x[k]) / hk;
  const double s2 = s * s, s3 = s2 * s;
  const double h00 = 2 * s3 - 3 * s2 + 1, h10 = s3 - 2 * s2 + s;
  const double h01 = -2 * s3 + 3 * s2, h11 = s3 - s2;
  if (derivative) {
    const double d00 = (6 * s2 - 6 * s) / hk, d10 = 3 * s2 - 4 * s + 1;
    const double d01 = (-6 * s2 + 6 * s) / hk, d11 = 3 * s2 - 2 * s;
    *derivative = d00 * y[k] + d10 * slope[k] + d01 * y[k + 1] + d11 * slope[k + 1];
  }
  return h00 * y[k] + h10 * hk * slope[k] + h01 * y[k + 1] + h11 * hk * slope[k + 1];
}

}  // namespace seat_agent
