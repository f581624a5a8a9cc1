// A fleet's rotation, pure: which passengers fly which aircraft on each leg (some change
// aircraft, so their profile must follow them), which seat units are installed where, and the
// unit moved from one aircraft to another after the first leg. The same seed plans the same
// rotation.
//
//   auto r = fleet_sim::plan_rotation({.aircraft = 2, .legs = 2, .seats = 6, .seed = 1});
//   r.legs[1][1].passengers   // aircraft 2's second leg: half of them flew aircraft 1's first
//   r.moves[0]                // {"SU-C-FSAA-1A", from C-FSAA to C-FSAB at 1A, from leg 1}
#pragma once

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace fleet_sim {

struct Traveller {
  std::string passenger_id{};  // pseudonymous, as the airline's systems give it
  std::string body{};          // the simulator's preset: f or m and a stature percentile
  std::string posture = "upright";
  double recline_deg = 100;
};

// One aircraft's leg: who sits where (cabin order), the units in its seats, whether the units
// are recalibrated after the flight (the first leg: so each unit has a calibration set to take
// along), and which of its passengers flew an earlier leg on another aircraft.
struct AircraftLeg {
  std::string aircraft_id{};
  std::vector<Traveller> passengers{};
  std::vector<std::pair<std::string, std::string>> units{};  // seat id, unit serial
  bool recalibrate = false;
  std::vector<std::string> returning{};  // passenger ids
};

// A unit taken out of from_aircraft's seat and put into to_aircraft's, from leg `leg` on.
struct UnitMove {
  std::string unit_serial{};
  std::string from_aircraft{};
  std::string to_aircraft{};
  std::string seat_id{};
  int leg = 1;  // 0-based: the first leg it flies on to_aircraft
};

struct RotationOptions {
  int aircraft = 2;  // 2..8
  int legs = 2;      // 2..10
  int seats = 6;     // 2..60
  std::uint64_t seed = 1;
};

struct Rotation {
  std::vector<std::vector<AircraftLeg>> legs{};  // [leg][aircraft]
  std::vector<UnitMove> moves{};
};

// Throws std::invalid_argument when an option is out of its range.
Rotation plan_rotation(const RotationOptions& options);

// The aircraft's registration: C-FSAA, C-FSAB, ...
std::string aircraft_id(int index);
// cabin-sim's seat ids in cabin order: 1A..1F, 2A, ...
std::string seat_id(int index);
// cabin-sim --passengers: one traveller a line.
std::string passengers_text(const AircraftLeg& leg);
// cabin-ctl manifest: one passenger id a line.
std::string manifest_text(const AircraftLeg& leg);

}  // namespace fleet_sim
