#include "sensing/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace seat_agent {
namespace {

constexpr std::size_t kA1 = 0, kA2 = 1, kA3 = 2, kA4 = 3, kA5 = 4;

double box_cost(const RegionArray& s, const ComfortBox& box, double mu) {
  double cost = 0;
  for (std::size_t i = 0; i < mat::kRegionCount; ++i) {
    const double q = std::clamp(s[i], mu * box.lo[i], mu * box.hi[i]);
    cost += (s[i] - q) * (s[i] - q);
  }
  return cost;
}

}  // namespace

ComfortBox zenk_2008_box() {
  ComfortBox box;
  box.lo[kA1] = 0.05, box.hi[kA1] = 0.12;
  box.lo[kA2] = 0.00, box.hi[kA2] = 0.03;
  box.lo[kA3] = 0.00, box.hi[kA3] = 0.03;
  box.lo[kA4] = 0.11, box.hi[kA4] = 0.34;
  box.lo[kA5] = 0.24, box.hi[kA5] = 0.38;
  return box;
}

ComfortBox mergl_2006_box() {
  ComfortBox box = zenk_2008_box();
  box.lo[kA4] = 0.20, box.hi[kA4] = 0.50;
  return box;
}

BoxFit fit_box(const RegionArray& share, const ComfortBox& box) {
  double sum_lo = 0, sum_hi = 0;
  for (std::size_t i = 0; i < mat::kRegionCount; ++i) sum_lo += box.lo[i], sum_hi += box.hi[i];
  const double mu_min = 1.0 / sum_hi;
  const double mu_max = sum_lo > 0 ? 1.0 / sum_lo : 1e6;
  // The cost is piecewise quadratic in mu with breaks where s_i = mu lo_i or mu hi_i: minimise
  // each piece exactly (at most 12 pieces).
  std::array<double, 2 * mat::kRegionCount + 2> points{};
  std::size_t count = 0;
  points[count++] = mu_min;
  points[count++] = mu_max;
  for (std::size_t i = 0; i < mat::kRegionCount; ++i) {
    for (const double bound : {box.lo[i], box.hi[i]}) {
      if (bound > 0) {
        const double mu = share[i] / bound;
        if (mu > mu_min && mu < mu_max) points[count++] = mu;
      }
    }
  }
  std::sort(points.begin(), points.begin() + static_cast<std::ptrdiff_t>(count));
  double best_mu = mu_min, best_cost = box_cost(share, box, mu_min);
  for (std::size_t p = 0; p + 1 < count; ++p) {
    const double a = points[p], b = points[p + 1], mid = 0.5 * (a + b);
    // On this piece each clamped term is (s_i - mu c_i)^2 with c_i = lo_i or hi_i.
    double qa = 0, qb = 0;
    for (std::size_t i = 0; i < mat::kRegionCount; ++i) {
      double c = 0;
      if (share[i] > mid * box.hi[i])
        c = box.hi[i];
      else if (share[i] < mid * box.lo[i])
        c = box.lo[i];
      qa += c * c;
      qb += c * share[i];
    }
    const double mu = qa > 0 ? std::clamp(qb / qa, a, b) : a;
    const double cost = box_cost(share, box, mu);
    if (cost < best_cost) best_cost = cost, best_mu = mu;
  }
  const double end_cost = box_cost(share, box, mu_max);
  if (end_cost < best_cost) best_cost = end_cost, best_mu = mu_max;
  BoxFit fit;
  fit.scale = best_mu;
  fit.distance = std::sqrt(best_cost);
  for (std::size_t i = 0; i < mat::kRegionCount; ++i) {
    fit.nearest_share[i] = std::clamp(share[i], best_mu * box.lo[i], best_mu * box.hi[i]);
  }
  return fit;
}

Metrics compute_metrics(const mat::MatSpec& spec, const MetricsConfig& config,
                        const PressureMap& map) {
  Metrics m;
  m.t_ms = map.t_ms;
  m.excluded_count = map.excluded_count;
  m.saturated_count = map.saturated_count;
  m.creep_held_count = map.creep_held_count;
  const std::size_t n = spec.sensor_count();
  std::array<int, mat::kRegionCount> region_sensors{};
  RegionArray region_active_force{};
  double sum_p = 0, sum_fx = 0, sum_fy = 0;
  std::size_t peak_i = n;
  for (std::size_t i = 0; i < n; ++i) {
    const mat::SensorSpec& s = spec.sensors[i];
    const auto r = static_cast<std::size_t>(s.region);
    ++region_sensors[r];
    if (!map.valid(i)) continue;
    ++m.valid_count;
    ++m.region_valid_count[r];
    const double p = map.pressure_kpa[i];
    m.region_peak_kpa[r] = std::max(m.region_peak_kpa[r], p);
    if (p < config.active_threshold_kpa) continue;
    const double f = map.force_n[i];
    ++m.active_count;
    sum_p += p;
    m.total_force_n += f;
    sum_fx += f * spec.x_m(s);
    sum_fy += f * spec.y_m(s);
    region_active_force[r] += f;
    if (peak_i == n || p > map.pressure_kpa[peak_i]) peak_i = i;
  }
  if (m.active_count == 0 || !(m.total_force_n > 0)) {
    m.active_count = 0;
    m.total_force_n = 0;
    return m;
  }
  m.has_contact = true;
  const double ea = m.active_count;
  m.contact_area_m2 = ea * spec.element_area_m2();
  m.mean_kpa = sum_p / ea;
  m.peak_kpa = map.pressure_kpa[peak_i];
  m.peak_sensor_id = static_cast<int>(peak_i) + 1;
  m.cop_x_m = sum_fx / m.total_force_n;
  m.cop_y_m = sum_fy / m.total_force_n;

  // Second pass: spread about the mean (two passes: no cancellation), peak window.
  double sum_sq = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (!map.valid(i) || map.pressure_kpa[i] < config.active_threshold_kpa) continue;
    const double d = map.pressure_kpa[i] - m.mean_kpa;
    sum_sq += d * d;
  }
  m.sd_kpa = std::sqrt(sum_sq / ea);
  m.cv_percent = m.sd_kpa / m.mean_kpa * 100.0;
  m.brd_percent = sum_sq / (4.0 * ea * m.mean_kpa * m.mean_kpa) * 100.0;  // Eq. 3-37

  const mat::SensorSpec& peak = spec.sensors[peak_i];
  const int rad = config.ppi_radius;
  double window_sum = 0, window_active_sum = 0;
  int window_count = 0;
  for (int row = std::max(0, peak.row - rad); row <= std::min(spec.rows - 1, peak.row + rad);
       ++row) {
    for (int col = std::max(0, peak.col - rad); col <= std::min(spec.cols - 1, peak.col + rad);
         ++col) {
      const int s = map.grid_sensor[static_cast<std::size_t>(row * spec.cols + col)];
      if (s < 0 || !map.valid(static_cast<std::size_t>(s))) continue;
      const double p = map.pressure_kpa[static_cast<std::size_t>(s)];
      window_sum += p;
      ++window_count;
      if (p >= config.active_threshold_kpa) window_active_sum += p;
    }
  }
  m.ppi_kpa = window_sum / window_count;
  m.dispersion_index_percent = window_active_sum / sum_p * 100.0;

  // Region load: a region's excluded sensors are taken at its valid sensors' mean force, so one
  // dead sensor does not shift load to the other regions.
  double region_total = 0;
  for (std::size_t r = 0; r < mat::kRegionCount; ++r) {
    m.region_force_n[r] = m.region_valid_count[r] > 0
                              ? region_active_force[r] * region_sensors[r] / m.region_valid_count[r]
                              : 0.0;
    region_total += m.region_force_n[r];
  }
  for (std::size_t r = 0; r < mat::kRegionCount; ++r) {
    m.region_share[r] = m.region_force_n[r] / region_total;
  }
  m.zenk = fit_box(m.region_share, zenk_2008_box());
  m.mergl = fit_box(m.region_share, mergl_2006_box());
  return m;
}

void MetricsAccumulator::add(const Metrics& metrics) {
  if (frames_ > 0 && metrics.t_ms > prev_t_ms_) {
    const double dt_s = std::min(metrics.t_ms - prev_t_ms_, max_gap_ms_) * 1e-3;
    observed_s_ += dt_s;
    for (std::size_t k = 0; k < kPressureThresholdsKpa.size(); ++k) {
      const double threshold = kPressureThresholdsKpa[k];
      for (std::size_t r = 0; r < mat::kRegionCount; ++r) {
        if (prev_region_peak_[r] >= threshold) region_s_[r][k] += dt_s;
      }
      if (prev_peak_ >= threshold) mat_s_[k] += dt_s;
    }
  }
  prev_t_ms_ = metrics.t_ms;
  prev_region_peak_ = metrics.region_peak_kpa;
  prev_peak_ = 0;
  for (const double p : metrics.region_peak_kpa) prev_peak_ = std::max(prev_peak_, p);
  ++frames_;
}

void MetricsAccumulator::reset() { *this = MetricsAccumulator(max_gap_ms_); }

}  // namespace seat_agent
