// Timed events for the simulated seat, from a small text file (docs/simulator.md, "Seat scenario
// files"): one event per line, `T_S EVENT [key=value ...]`, '#' starts a comment, e.g.
//
//   0     sit_down passenger=m50 posture=upright recline_deg=100
//   20    recline deg=115 rate_deg_s=2
//   30    flight cruise_kpa=77.9 cruise_s=600
//   45    sensor_dead id=12
//   60    rapid_decompression final_kpa=18.8 tau_s=3
//
//   sim::SeatScenario s = sim::SeatScenario::load("seat.scn");   // throws "FILE:LINE: what"
//   model.schedule(s);
#pragma once

#include <map>
#include <string>
#include <vector>

namespace sim {

struct SeatScenarioEvent {
  double t_s = 0;
  std::string name;                           // one of SeatScenario::event_names()
  std::map<std::string, std::string> params;  // validated against the event's keys at parse time
  int line = 0;

  double number(const std::string& key, double fallback) const;
  std::string text(const std::string& key, const std::string& fallback) const;
};

struct SeatScenario {
  std::vector<SeatScenarioEvent> events;  // sorted by t_s (stable for equal times)
  std::string origin;

  static SeatScenario load(const std::string& path);
  static SeatScenario parse(const std::string& text, const std::string& origin);
  // Each event with the keys it accepts.
  static const std::map<std::string, std::vector<std::string>>& event_keys();
};

}  // namespace sim
