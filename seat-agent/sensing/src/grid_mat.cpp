#include "sensing/grid_mat.hpp"

#include <algorithm>
#include <cmath>

namespace seat_agent {

mat::MatSpec make_grid_mat(int rows, int cols, double pitch_along_m, double pitch_across_m,
                           const std::string& name) {
  mat::MatSpec spec;
  spec.name = name;
  spec.rows = rows;
  spec.cols = cols;
  spec.pitch_along_m = pitch_along_m;
  spec.pitch_across_m = pitch_across_m;
  spec.active_area_m2 = pitch_along_m * pitch_across_m;
  spec.max_force_n = 1e9;
  spec.curves.push_back({"identity", 0.0, 1.0, 0.0, 0.0, 0});
  // Thesis grid: 12 rows, A1 = top 2 (1/6); 6 cols, A2/A3 = one each side (1/6); A5 = rows 0..4.
  const int a1_rows = std::max(1, static_cast<int>(std::lround(rows / 6.0)));
  const int side_cols = cols >= 3 ? std::max(1, static_cast<int>(std::lround(cols / 6.0))) : 0;
  const int lumbar_rows = (rows - a1_rows + 1) / 2;
  int id = 1;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      mat::Region region;
      if (r >= rows - a1_rows)
        region = mat::Region::kA1;
      else if (c < side_cols)
        region = mat::Region::kA2;
      else if (c >= cols - side_cols)
        region = mat::Region::kA3;
      else
        region = r < lumbar_rows ? mat::Region::kA5 : mat::Region::kA4;
      spec.sensors.push_back({id++, r, c, 0, region, 1.0});
    }
  }
  spec.validate("grid mat '" + name + "'");
  return spec;
}

}  // namespace seat_agent
