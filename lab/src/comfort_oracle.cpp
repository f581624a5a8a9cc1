#include "lab/comfort_oracle.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <utility>

#include "firmware_bridge/board_frame.hpp"

namespace lab {
namespace fb = firmware_bridge;
namespace {

// A grid point as whole fine steps from min_kpa: exact keys for points seen twice.
using Index = std::pair<int, int>;

struct Search {
  const SteadyStateFn& plant;
  const OracleGrid& grid;
  const OracleLimits& limits;
  const seat_agent::ControllerConfig& cost;
  std::map<Index, std::pair<ComfortPoint, double>>
      seen;  // point -> comfort, cost (inf: not feasible)
  int evaluated = 0;

  std::array<double, 2> kpa_of(const Index& i) const {
    return {grid.min_kpa + i.first * grid.fine_step_kpa,
            grid.min_kpa + i.second * grid.fine_step_kpa};
  }

  bool feasible(const ComfortPoint& p) const {
    const bool raised_over_limit =
        p.peak_kpa > limits.peak_limit_kpa && limits.start.peak_kpa <= limits.peak_limit_kpa;
    return p.valid && p.brd_percent <= limits.start.brd_percent && !raised_over_limit;
  }

  double score(const ComfortPoint& p) const {
    return feasible(p) ? seat_agent::comfort_cost(cost, p.brd_percent, p.box_distance, p.peak_kpa)
                       : std::numeric_limits<double>::infinity();
  }

  void visit(const Index& i) {
    if (seen.contains(i)) return;
    const ComfortPoint p = plant(kpa_of(i));
    ++evaluated;
    seen.emplace(i, std::make_pair(p, score(p)));
  }
};

int steps_of(double span_kpa, double step_kpa) {
  return static_cast<int>(std::floor(span_kpa / step_kpa + 1e-9));
}

}  // namespace

std::vector<std::string> OracleGrid::validate() const {
  std::vector<std::string> problems;
  const auto need = [&](bool ok, const char* what) {
    if (!ok) problems.emplace_back(what);
  };
  need(min_kpa >= 0 && max_kpa > min_kpa && max_kpa < 6.0,
       "min_kpa and max_kpa must satisfy 0 <= min_kpa < max_kpa < 6 (the supervisor vents at 6)");
  need(fine_step_kpa > 0 && fine_step_kpa <= max_kpa - min_kpa,
       "fine_step_kpa must be in (0, max_kpa - min_kpa]");
  const double ratio = coarse_step_kpa / fine_step_kpa;
  need(coarse_step_kpa >= fine_step_kpa && std::abs(ratio - std::round(ratio)) < 1e-6,
       "coarse_step_kpa must be a whole multiple of fine_step_kpa");
  need(refine_span_kpa >= 0, "refine_span_kpa must be >= 0");
  need(refine_candidates >= 1, "refine_candidates must be >= 1");
  return problems;
}

OracleOptimum search_oracle(const SteadyStateFn& plant, const OracleGrid& grid,
                            const OracleLimits& limits, const seat_agent::ControllerConfig& cost,
                            bool coupled) {
  if (const auto problems = grid.validate(); !problems.empty()) {
    std::string text = "invalid oracle grid:";
    for (const auto& p : problems) text += " " + p + ";";
    throw std::invalid_argument(text);
  }
  Search s{plant, grid, limits, cost, {}, 0};
  const int last = steps_of(grid.max_kpa - grid.min_kpa, grid.fine_step_kpa);
  const int stride = static_cast<int>(std::lround(grid.coarse_step_kpa / grid.fine_step_kpa));
  // Coarse pass, in a serpentine so that each point is next to the one before (a plant that
  // solves by continuation starts next to its answer).
  const int coarse_last = (last / stride) * stride;
  for (int a = 0, row = 0; a <= coarse_last; a += stride, ++row) {
    if (coupled) {
      s.visit({a, a});
      continue;
    }
    for (int k = 0; k <= coarse_last; k += stride) s.visit({a, row % 2 == 0 ? k : coarse_last - k});
  }
  // Fine pass around the best coarse points.
  std::vector<std::pair<double, Index>> ranked;
  for (const auto& [i, value] : s.seen) {
    if (std::isfinite(value.second)) ranked.emplace_back(value.second, i);
  }
  std::sort(ranked.begin(), ranked.end());
  const int span = steps_of(grid.refine_span_kpa, grid.fine_step_kpa);
  const std::size_t n = std::min(ranked.size(), static_cast<std::size_t>(grid.refine_candidates));
  for (std::size_t c = 0; c < n; ++c) {
    const Index centre = ranked[c].second;
    const int a0 = std::max(0, centre.first - span), a1 = std::min(last, centre.first + span);
    if (coupled) {
      for (int a = a0; a <= a1; ++a) s.visit({a, a});
      continue;
    }
    const int b0 = std::max(0, centre.second - span), b1 = std::min(last, centre.second + span);
    for (int a = a0, row = 0; a <= a1; ++a, ++row) {
      for (int k = 0; k <= b1 - b0; ++k) s.visit({a, row % 2 == 0 ? b0 + k : b1 - k});
    }
  }
  // The start is always a candidate: the oracle never does worse than leaving the seat alone.
  OracleOptimum best;
  best.gauge_kpa = limits.start_kpa;
  best.comfort = limits.start;
  best.cost = seat_agent::comfort_cost(cost, limits.start.brd_percent, limits.start.box_distance,
                                       limits.start.peak_kpa);
  double best_sum_kpa = limits.start_kpa[0] + limits.start_kpa[1];
  for (const auto& [i, value] : s.seen) {
    const auto kpa = s.kpa_of(i);
    const double sum_kpa = kpa[0] + kpa[1];
    if (value.second < best.cost || (value.second == best.cost && sum_kpa < best_sum_kpa)) {
      best.gauge_kpa = kpa;
      best.comfort = value.first;
      best.cost = value.second;
      best_sum_kpa = sum_kpa;
    }
  }
  best.points_evaluated = s.evaluated;
  return best;
}

FillTime minimum_fill_time(FillPlant& plant, const std::array<double, 2>& target_kpa, bool coupled,
                           const FillOptions& options) {
  // A "channel" is one air-spring, or with coupled valves the pair judged on its mean.
  const auto signal = [&](const std::array<double, 2>& kpa) {
    return coupled ? std::array<double, 2>{0.5 * (kpa[0] + kpa[1]), 0.0} : kpa;
  };
  const std::array<double, 2> target =
      signal(target_kpa);  // coupled: channel 1's target is unused (0 = never moves)
  const int channels = coupled ? 1 : 2;
  std::array<double, 2> now = signal(plant.gauge_kpa());
  std::array<int, 2> direction{};  // +1 filling, -1 venting, 0 there
  std::array<double, 2> done_s{};
  constexpr double kThereKpa = 1e-6;
  for (int k = 0; k < channels; ++k) {
    const double error = target[k] - now[k];
    direction[k] = error > kThereKpa ? 1 : (error < -kThereKpa ? -1 : 0);
  }
  double t_s = 0;
  const auto moving = [&] {
    return std::any_of(direction.begin(), direction.begin() + channels, [](int d) { return d; });
  };
  while (moving() && t_s < options.max_s) {
    std::uint8_t valves = 0;
    std::uint8_t volts = 0;
    for (int k = 0; k < channels; ++k) {
      const std::uint8_t fill = coupled ? (fb::kValveFill1 | fb::kValveFill2)
                                        : (k == 0 ? fb::kValveFill1 : fb::kValveFill2);
      const std::uint8_t vent = coupled ? (fb::kValveVent1 | fb::kValveVent2)
                                        : (k == 0 ? fb::kValveVent1 : fb::kValveVent2);
      if (direction[k] > 0) {
        valves |= fb::kValveInlet | fill;
        volts = options.full_volts;
      } else if (direction[k] < 0) {
        valves |= vent;
      }
    }
    plant.step(options.step_s, valves, volts);
    t_s += options.step_s;
    const std::array<double, 2> next = signal(plant.gauge_kpa());
    for (int k = 0; k < channels; ++k) {
      if (direction[k] == 0 || direction[k] * (next[k] - target[k]) < 0) continue;
      // Crossed within this step: when, by linear interpolation.
      const double rise = next[k] - now[k];
      const double f = std::abs(rise) > 0 ? std::clamp((target[k] - now[k]) / rise, 0.0, 1.0) : 1.0;
      done_s[k] = t_s - options.step_s + f * options.step_s;
      direction[k] = 0;
    }
    now = next;
  }
  if (moving()) return {options.max_s, false};
  return {std::max(done_s[0], done_s[1]), true};
}

}  // namespace lab
