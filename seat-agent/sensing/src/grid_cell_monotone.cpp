#include <algorithm>
#include <vector>

#include "grid_cell_fits.hpp"

namespace seat_agent::grid_fit {

CellCalibration fit_monotone_cell(std::span<const CellPoint> points) {
  // Counts are the noisy variable (the loads are known), so counts are regressed on load: files
  // at one load are averaged, then adjacent loads whose mean counts do not rise are pooled.
  std::vector<CellPoint> sorted(points.begin(), points.end());
  std::sort(sorted.begin(), sorted.end(), [](const CellPoint& x, const CellPoint& y) {
    return x.load < y.load || (x.load == y.load && x.count < y.count);
  });
  struct Block {
    double weight = 0, count_sum = 0, load_sum = 0;
    double count() const { return count_sum / weight; }
  };
  std::vector<Block> blocks;
  for (std::size_t i = 0; i < sorted.size();) {
    Block b;
    const double load = sorted[i].load;
    for (; i < sorted.size() && sorted[i].load == load; ++i) {
      b.weight += 1;
      b.count_sum += sorted[i].count;
      b.load_sum += load;
    }
    blocks.push_back(b);
    while (blocks.size() >= 2 && blocks[blocks.size() - 2].count() >= blocks.back().count()) {
      const Block top = blocks.back();
      blocks.pop_back();
      blocks.back().weight += top.weight;
      blocks.back().count_sum += top.count_sum;
      blocks.back().load_sum += top.load_sum;
    }
  }
  CellCalibration cell;
  if (blocks.empty()) return cell;
  cell.calibrated = true;
  for (const Block& b : blocks) {
    cell.knot_counts.push_back(b.count());
    cell.knot_loads.push_back(b.load_sum / b.weight);
  }
  cell.count_min = cell.knot_counts.front();
  cell.count_max = cell.knot_counts.back();
  return cell;
}

}  // namespace seat_agent::grid_fit
