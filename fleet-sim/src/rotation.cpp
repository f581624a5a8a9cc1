#include "fleet_sim/rotation.hpp"

#include <algorithm>
#include <cstdio>
#include <random>
#include <stdexcept>

namespace fleet_sim {

std::string aircraft_id(int index) { return std::string("C-FSA") + static_cast<char>('A' + index); }

std::string seat_id(int index) {
  return std::to_string(index / 6 + 1) + static_cast<char>('A' + index % 6);
}

namespace {

std::string unit_serial(const std::string& aircraft, const std::string& seat) {
  return "SU-" + aircraft + "-" + seat;
}

// A new passenger: ids as an airline's pseudonyms, bodies and postures varied as cabin-sim's.
Traveller new_traveller(int number, std::mt19937_64& rng) {
  static constexpr int kPercentiles[] = {5, 25, 50, 75, 95};
  std::uniform_int_distribution<int> percentile(0, 4);
  std::uniform_int_distribution<int> recline_step(0, 3);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  char id[32];
  std::snprintf(id, sizeof id, "pax-%04d-%04x", number, static_cast<unsigned>(rng() & 0xFFFFu));
  char body[8];
  std::snprintf(body, sizeof body, "%c%02d", number % 2 == 0 ? 'f' : 'm',
                kPercentiles[percentile(rng)]);
  Traveller t{.passenger_id = id, .body = body};
  t.recline_deg = 100.0 + 5.0 * recline_step(rng);
  t.posture = unit(rng) < 0.2 ? "slouched" : "upright";
  return t;
}

}  // namespace

Rotation plan_rotation(const RotationOptions& o) {
  if (o.aircraft < 2 || o.aircraft > 8) {
    throw std::invalid_argument("--aircraft " + std::to_string(o.aircraft) + " is outside 2..8");
  }
  if (o.legs < 2 || o.legs > 10) {
    throw std::invalid_argument("--legs " + std::to_string(o.legs) + " is outside 2..10");
  }
  if (o.seats < 2 || o.seats > 60) {
    throw std::invalid_argument("--seats " + std::to_string(o.seats) + " is outside 2..60");
  }
  std::mt19937_64 rng(o.seed);
  int next_passenger = 1;
  Rotation r;
  // Every aircraft starts with its own units; after the first leg the first aircraft's unit at
  // the first seat goes to the second aircraft's first seat, a spare takes its place, and the
  // second aircraft's unit there goes to the shop.
  const std::string moved_seat = seat_id(0);
  const UnitMove move{.unit_serial = unit_serial(aircraft_id(0), moved_seat),
                      .from_aircraft = aircraft_id(0),
                      .to_aircraft = aircraft_id(1),
                      .seat_id = moved_seat,
                      .leg = 1};
  r.moves.push_back(move);
  for (int leg = 0; leg < o.legs; ++leg) {
    std::vector<AircraftLeg> aircraft;
    for (int a = 0; a < o.aircraft; ++a) {
      AircraftLeg l{.aircraft_id = aircraft_id(a), .recalibrate = leg == 0};
      // Half the cabin (at least one) flew the previous leg on the next aircraft round, taken
      // from that leg's new passengers: each has flown that one aircraft only, so a profile this
      // aircraft's hub holds for them can only have come from the ground.
      if (leg > 0) {
        const AircraftLeg& before = r.legs[leg - 1][(a + 1) % o.aircraft];
        const std::size_t first_new = before.returning.size();
        const int returning = std::max(1, o.seats / 2);
        for (int i = 0; i < returning; ++i) {
          const Traveller& t = before.passengers[first_new + static_cast<std::size_t>(i)];
          l.passengers.push_back(t);
          l.returning.push_back(t.passenger_id);
        }
      }
      while (static_cast<int>(l.passengers.size()) < o.seats) {
        l.passengers.push_back(new_traveller(next_passenger++, rng));
      }
      for (int s = 0; s < o.seats; ++s) {
        const std::string seat = seat_id(s);
        std::string serial = unit_serial(l.aircraft_id, seat);
        if (leg >= move.leg && seat == move.seat_id) {
          if (l.aircraft_id == move.from_aircraft) serial = "SU-SPARE-" + l.aircraft_id;
          if (l.aircraft_id == move.to_aircraft) serial = move.unit_serial;
        }
        l.units.emplace_back(seat, serial);
      }
      aircraft.push_back(std::move(l));
    }
    r.legs.push_back(std::move(aircraft));
  }
  return r;
}

std::string passengers_text(const AircraftLeg& leg) {
  std::string text = "# " + leg.aircraft_id + ": passenger body posture recline_deg\n";
  char line[96];
  for (const Traveller& t : leg.passengers) {
    std::snprintf(line, sizeof line, "%s %s %s %.0f\n", t.passenger_id.c_str(), t.body.c_str(),
                  t.posture.c_str(), t.recline_deg);
    text += line;
  }
  return text;
}

std::string manifest_text(const AircraftLeg& leg) {
  std::string text = "# " + leg.aircraft_id + "'s next flight\n";
  for (const Traveller& t : leg.passengers) text += t.passenger_id + "\n";
  return text;
}

}  // namespace fleet_sim
