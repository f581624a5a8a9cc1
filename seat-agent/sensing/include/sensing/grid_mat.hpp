// A MatSpec for a plain R x C grid, for mats that come without a mat file (CSV data from other
// mats): sensor IDs row-major from row 0 (bottom), one cell's area as the active area, and the
// thesis region layout scaled to the grid (A1 the top 1/6 of rows; A2/A3 the outer 1/6 of
// columns each below it; A5 the lower half of the rest, A4 the upper half). Its one curve is
// F = G (uS -> N) so the mat validates; CSV data enters the pipeline as pressure, not conductance.
//
//   mat::MatSpec spec = seat_agent::make_grid_mat(28, 56, 0.01, 0.01, "willowec-velostat");
#pragma once

#include <string>

#include "mat/mat_spec.hpp"

namespace seat_agent {

mat::MatSpec make_grid_mat(int rows, int cols, double pitch_along_m, double pitch_across_m,
                           const std::string& name = "grid");

}  // namespace seat_agent
