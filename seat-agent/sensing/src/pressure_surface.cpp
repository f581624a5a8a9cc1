#include "sensing/pressure_surface.hpp"

#include <algorithm>
#include <cmath>

namespace seat_agent {

NaturalSpline::NaturalSpline(std::vector<double> x, std::vector<double> y)
    : x_(std::move(x)), y_(std::move(y)), m_(x_.size(), 0.0) {
  const std::size_t n = x_.size();
  if (n < 3) return;  // 1 point: constant; 2 points: linear (m = 0)
  // Tridiagonal system for the interior second derivatives, m_0 = m_{n-1} = 0 (natural ends):
  // h_{k-1} m_{k-1} + 2 (h_{k-1} + h_k) m_k + h_k m_{k+1} = 6 (d_k - d_{k-1}). Thomas algorithm.
  std::vector<double> diag(n, 0.0), rhs(n, 0.0), upper(n, 0.0);
  for (std::size_t k = 1; k + 1 < n; ++k) {
    const double h0 = x_[k] - x_[k - 1], h1 = x_[k + 1] - x_[k];
    diag[k] = 2.0 * (h0 + h1);
    upper[k] = h1;
    rhs[k] = 6.0 * ((y_[k + 1] - y_[k]) / h1 - (y_[k] - y_[k - 1]) / h0);
    if (k > 1) {
      const double w = h0 / diag[k - 1];
      diag[k] -= w * upper[k - 1];
      rhs[k] -= w * rhs[k - 1];
    }
  }
  for (std::size_t k = n - 2; k >= 1; --k) {
    m_[k] = (rhs[k] - upper[k] * m_[k + 1]) / diag[k];
    if (k == 1) break;
  }
}

double NaturalSpline::operator()(double t) const {
  const std::size_t n = x_.size();
  if (n == 0) return 0.0;
  if (n == 1) return y_[0];
  // Linear continuation outside the nodes, with the end slopes.
  auto slope_at = [&](std::size_t k, bool left_end) {
    const std::size_t a = left_end ? k : k - 1;
    const double h = x_[a + 1] - x_[a];
    const double d = (y_[a + 1] - y_[a]) / h;
    return left_end ? d - h * (2.0 * m_[a] + m_[a + 1]) / 6.0
                    : d + h * (m_[a] + 2.0 * m_[a + 1]) / 6.0;
  };
  if (t <= x_[0]) return y_[0] + (t - x_[0]) * slope_at(0, true);
  if (t >= x_[n - 1]) return y_[n - 1] + (t - x_[n - 1]) * slope_at(n - 1, false);
  const std::size_t k =
      static_cast<std::size_t>(std::upper_bound(x_.begin(), x_.end(), t) - x_.begin()) - 1;
  const double h = x_[k + 1] - x_[k];
  const double a = (x_[k + 1] - t) / h, b = (t - x_[k]) / h;
  return a * y_[k] + b * y_[k + 1] +
         ((a * a * a - a) * m_[k] + (b * b * b - b) * m_[k + 1]) * h * h / 6.0;
}

PressureSurface::PressureSurface(const mat::MatSpec& spec, const PressureMap& map)
    : rows_(spec.rows), cols_(spec.cols) {
  for (int c = 0; c < cols_; ++c) xs_.push_back(c * spec.pitch_across_m);
  for (int r = 0; r < rows_; ++r) ys_.push_back(r * spec.pitch_along_m);
  const auto cells = static_cast<std::size_t>(rows_ * cols_);
  nodes_.assign(cells, 0.0);
  std::vector<char> known(cells, 0);
  for (std::size_t k = 0; k < cells; ++k) {
    const int s = map.grid_sensor[k];
    if (s >= 0 && map.valid(static_cast<std::size_t>(s))) {
      nodes_[k] = map.pressure_kpa[static_cast<std::size_t>(s)];
      known[k] = 1;
    }
  }
  std::vector<double> filled = nodes_;
  for (int r = 0; r < rows_; ++r) {
    for (int c = 0; c < cols_; ++c) {
      const auto k = static_cast<std::size_t>(r * cols_ + c);
      if (known[k]) continue;
      double sum = 0;
      int count = 0;
      const int dr[4] = {-1, 1, 0, 0}, dc[4] = {0, 0, -1, 1};
      for (int d = 0; d < 4; ++d) {
        const int rr = r + dr[d], cc = c + dc[d];
        if (rr < 0 || rr >= rows_ || cc < 0 || cc >= cols_) continue;
        const auto kk = static_cast<std::size_t>(rr * cols_ + cc);
        if (known[kk]) sum += nodes_[kk], ++count;
      }
      filled[k] = count > 0 ? sum / count : 0.0;
    }
  }
  nodes_ = std::move(filled);
  for (int r = 0; r < rows_; ++r) {
    const auto begin = nodes_.begin() + static_cast<std::ptrdiff_t>(r * cols_);
    row_splines_.emplace_back(xs_, std::vector<double>(begin, begin + cols_));
  }
}

double PressureSurface::at(double x_m, double y_m) const {
  std::vector<double> column(static_cast<std::size_t>(rows_));
  for (int r = 0; r < rows_; ++r)
    column[static_cast<std::size_t>(r)] = row_splines_[static_cast<std::size_t>(r)](x_m);
  return NaturalSpline(ys_, std::move(column))(y_m);
}

}  // namespace seat_agent
