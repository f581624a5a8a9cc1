// Who sits where: seat ids in cabin order (rows of six, A..F) and a varied population of
// passengers (sex, stature percentile, recline, posture) drawn from a seed, so the same seed
// seats the same cabin; or the passengers a file names (a fleet's rotation: the same person on
// another aircraft), and the seat units installed. Pure.
//
//   auto plan = cabin_sim::plan_cabin(30, /*seed=*/1);
//   cabin_sim::seat_passengers(plan, "pax-0001-3f2a m50 upright 105\n...", "leg2.txt");
//   cabin_sim::install_units(plan, {{"1A", "SU-1042"}});
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace cabin_sim {

struct SeatPlan {
  int index = 0;             // 0-based, cabin order
  std::string seat_id;       // "1A", "1B", ... "5F"
  std::string passenger;     // sim preset: f05 .. m95 (sex and stature percentile)
  std::string passenger_id;  // pseudonymous id for the hub, e.g. "pax-0001-3f2a"
  double recline_deg = 100;  // 100..115
  std::string posture = "upright";
  std::uint64_t seed = 1;   // the board simulator's noise seed
  std::string unit_serial;  // the seat unit installed here (its agent's unit_serial)
};

// seats: 1..200. Throws std::invalid_argument outside that.
std::vector<SeatPlan> plan_cabin(int seats, std::uint64_t seed);

// Replaces the drawn passengers with a file's, one a line in cabin order: the id, the body (a
// sim preset: f or m and a percentile 1..99), the posture (upright, slouched) and the recline
// (90..125 deg); '#' starts a comment. As many lines as seats. Throws std::invalid_argument
// naming origin and line.
void seat_passengers(std::vector<SeatPlan>& plan, const std::string& text,
                     const std::string& origin);

// Puts these units in at these seats (seat id -> serial; the others keep "SIM-<seat>"). Throws
// std::invalid_argument for a seat not in the cabin, an empty serial or one used twice.
void install_units(std::vector<SeatPlan>& plan,
                   const std::vector<std::pair<std::string, std::string>>& serial_by_seat);

// "3", "1C" or "all": the seats an action names. Throws std::invalid_argument with what was wrong.
std::vector<int> select_seats(const std::vector<SeatPlan>& plan, const std::string& which);

}  // namespace cabin_sim
