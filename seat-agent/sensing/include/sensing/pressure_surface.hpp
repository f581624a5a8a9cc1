// The pressure distribution as a continuous surface (thesis Eq. 3-5..3-7): a natural cubic
// spline through each row of sensors (across the mat), then a natural cubic spline along the
// mat through the row splines' values, so p(x, y) can be read anywhere. Built on demand (it
// allocates), not on the per-frame path.
//
//   seat_agent::PressureSurface surface(spec, map);
//   double p_kpa = surface.at(/*x_m=*/0.12, /*y_m=*/0.30);
//
// Nodes: sensor centres (MatSpec::x_m / y_m). Excluded sensors and empty grid places take the mean
// of their valid 4-neighbours (0 if none). Outside the nodes the splines continue linearly (the
// natural end condition); values are not clamped, so a spline may dip below 0 near steep edges.
#pragma once

#include <vector>

#include "mat/mat_spec.hpp"
#include "sensing/pressure_map.hpp"

namespace seat_agent {

// A natural cubic spline through (x_k, y_k), x strictly increasing, n >= 1.
class NaturalSpline {
 public:
  NaturalSpline() = default;
  NaturalSpline(std::vector<double> x, std::vector<double> y);
  double operator()(double t) const;

 private:
  std::vector<double> x_, y_, m_;  // m_: second derivatives at the nodes
};

class PressureSurface {
 public:
  PressureSurface(const mat::MatSpec& spec, const PressureMap& map);
  double at(double x_m, double y_m) const;  // kPa
  double node_kpa(int row, int col) const {
    return nodes_[static_cast<std::size_t>(row * cols_ + col)];
  }

 private:
  int rows_, cols_;
  std::vector<double> xs_, ys_;             // node coordinates across / along
  std::vector<double> nodes_;               // row-major, filled
  std::vector<NaturalSpline> row_splines_;  // one per row, in x
};

}  // namespace seat_agent
