#include "cabin_sim/population.hpp"

#include <cstdio>
#include <optional>
#include <random>
#include <stdexcept>

#include "common/numbers.hpp"

namespace cabin_sim {

std::vector<SeatPlan> plan_cabin(int seats, std::uint64_t seed) {
  if (seats < 1 || seats > 200) {
    throw std::invalid_argument("--seats " + std::to_string(seats) + " is outside 1..200");
  }
  std::mt19937_64 rng(seed);
  // The thesis's range and the middle: 5th to 95th percentile, both sexes.
  static constexpr int kPercentiles[] = {5, 25, 50, 75, 95};
  std::uniform_int_distribution<int> percentile(0, 4);
  std::uniform_int_distribution<int> recline_step(0, 3);  // 100, 105, 110, 115 deg
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::vector<SeatPlan> plan;
  for (int i = 0; i < seats; ++i) {
    SeatPlan s;
    s.index = i;
    s.seat_id = std::to_string(i / 6 + 1) + std::string(1, static_cast<char>('A' + i % 6));
    // Alternate sexes so even a small cabin has both; the percentile is drawn.
    char name[8];
    std::snprintf(name, sizeof name, "%c%02d", i % 2 == 0 ? 'f' : 'm',
                  kPercentiles[percentile(rng)]);
    s.passenger = name;
    char id[32];
    std::snprintf(id, sizeof id, "pax-%04d-%04x", i + 1, static_cast<unsigned>(rng() & 0xFFFFu));
    s.passenger_id = id;
    s.recline_deg = 100.0 + 5.0 * recline_step(rng);
    s.posture = unit(rng) < 0.2 ? "slouched" : "upright";
    s.seed = seed * 1000 + static_cast<std::uint64_t>(i) + 1;
    plan.push_back(s);
  }
  return plan;
}

std::vector<int> select_seats(const std::vector<SeatPlan>& plan, const std::string& which) {
  std::vector<int> out;
  if (which.empty() || which == "all") {
    for (const SeatPlan& s : plan) out.push_back(s.index);
    return out;
  }
  for (const SeatPlan& s : plan) {
    if (s.seat_id == which) return {s.index};
  }
  // A seat number, 1-based: digits only (no sign).
  if (which.find_first_not_of("0123456789") == std::string::npos) {
    const std::optional<int> n = common::parse_number<int>(which);
    if (n && *n >= 1 && *n <= static_cast<int>(plan.size())) return {*n - 1};
  }
  throw std::invalid_argument("seat '" + which + "' is not in this cabin (1.." +
                              std::to_string(plan.size()) + ", a seat id like " +
                              plan.front().seat_id + ", or all)");
}

}  // namespace cabin_sim
