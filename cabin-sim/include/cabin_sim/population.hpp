// Who sits where: seat ids in cabin order (rows of six, A..F) and a varied population of
// passengers (sex, stature percentile, recline, posture) drawn from a seed, so the same seed
// seats the same cabin. Pure.
//
//   for (const cabin_sim::SeatPlan& s : cabin_sim::plan_cabin(30, /*seed=*/1)) ...
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace cabin_sim {

struct SeatPlan {
  int index = 0;             // 0-based, cabin order
  std::string seat_id;       // "1A", "1B", ... "5F"
  std::string passenger;     // sim preset: f05 .. m95 (sex and stature percentile)
  std::string passenger_id;  // pseudonymous id for the hub, e.g. "pax-0001-3f2a"
  double recline_deg = 100;  // 100..115
  std::string posture = "upright";
  std::uint64_t seed = 1;  // the board simulator's noise seed
};

// seats: 1..200. Throws std::invalid_argument outside that.
std::vector<SeatPlan> plan_cabin(int seats, std::uint64_t seed);

// "3", "1C" or "all": the seats an action names. Throws std::invalid_argument with what was wrong.
std::vector<int> select_seats(const std::vector<SeatPlan>& plan, const std::string& which);

}  // namespace cabin_sim
