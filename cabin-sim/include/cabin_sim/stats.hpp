// Order statistics for the report: nearest-rank percentiles of a sample. Pure.
#pragma once

#include <cstddef>
#include <optional>
#include <vector>

namespace cabin_sim {

struct Summary {
  std::size_t count = 0;
  double min = 0, p50 = 0, p99 = 0, max = 0, mean = 0;
};

// Empty sample: nullopt.
std::optional<Summary> summarize(std::vector<double> values);
// Nearest-rank percentile (q in 0..100) of a sorted, non-empty sample.
double percentile_sorted(const std::vector<double>& sorted, double q);

}  // namespace cabin_sim
