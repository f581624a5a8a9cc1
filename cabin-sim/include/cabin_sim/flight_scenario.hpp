// A flight scenario: what the crew, the passengers, the aircraft and the faults do over a flight,
// as a small text file (docs/cabin-sim.md, "Flight scenario files"). One action per line,
// `T_S ACTION [ARG] [key=value ...]`, times in flight seconds (cabin-sim divides them by --speed),
// '#' starts a comment:
//
//   0     board over_s=240
//   300   phase taxi_out
//   2400  lockout on reason=turbulence
//   3000  decompression final_kpa=18.8 tau_s=3
//
//   cabin_sim::FlightScenario s = cabin_sim::FlightScenario::load("normal-flight.scn");  // throws
//
// Pure: parsing and validation only; errors say `FILE:LINE: what`.
#pragma once

#include <map>
#include <string>
#include <vector>

namespace cabin_sim {

struct FlightAction {
  double t_s = 0;    // flight seconds
  std::string name;  // one of FlightScenario::actions()
  std::string arg;   // the positional argument, for the actions that take one ("" otherwise)
  std::map<std::string, std::string> params;  // validated against the action's keys
  int line = 0;

  double number(const std::string& key, double fallback) const;
  std::string text(const std::string& key, const std::string& fallback) const;
  bool has(const std::string& key) const { return params.contains(key); }
};

struct ActionSpec {
  bool positional = false;                     // takes one positional argument
  std::vector<std::string> positional_values;  // allowed values (empty: any)
  std::vector<std::string> keys;
  std::vector<std::string> numeric_keys;  // must parse as finite numbers
};

struct FlightScenario {
  std::string origin;
  std::vector<FlightAction> actions;  // sorted by t_s, stable for equal times

  static FlightScenario load(const std::string& path);
  static FlightScenario parse(const std::string& text, const std::string& origin);
  static const std::map<std::string, ActionSpec>& actions_spec();

  bool contains(const std::string& action) const;
  // The first action that needs --hosts netns, or nullptr.
  const FlightAction* needing_hosts() const;
  double end_s() const;  // the `end` action's time, else the last action's
};

}  // namespace cabin_sim
