// What really happened at a seat, from seat-board-sim's --events log (JSON Lines, wall-clock
// stamped; docs/simulator.md "Board events"), and the checks the cabin report makes on it: how
// long after the true cabin pressure crossed 55.2 kPa the vent valves opened, whether the
// compressor ran inside a lockout window, how many frames went out. Pure: parse text, query.
//
//   cabin_sim::BoardTimeline t = cabin_sim::BoardTimeline::parse(text);
//   std::optional<double> ms = t.vent_latency_ms(t.crossings.front());
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace cabin_sim {

struct ActuatorChange {
  double wall_ms = 0;
  std::uint8_t valves = 0;  // firmware_bridge::ValveBit mask
  int volts = 0;
};

struct TruthSample {
  double wall_ms = 0;
  double cabin_kpa = 0;
  std::array<double, 2> gauge_kpa{};
  bool occupied = false;
  double brd_pct = 0;
  std::uint64_t frames_sent = 0;
  std::uint64_t frames_sent_commanded = 0;
};

struct BoardTimeline {
  std::optional<double> start_wall_ms;
  std::vector<ActuatorChange> changes;  // in time order; before the first: all off
  std::vector<double> crossings;        // wall ms the true cabin pressure fell below 55.2 kPa
  std::vector<TruthSample> truth;       // about once a second
  std::optional<std::uint64_t> final_frames_sent;            // from the stop line
  std::optional<std::uint64_t> final_frames_sent_commanded;  // ditto
  int malformed_lines = 0;

  static BoardTimeline parse(const std::string& text);

  // The actuators in force at wall_ms.
  ActuatorChange at(double wall_ms) const;
  // From a crossing to the first moment both vent valves are open (0 when they already were);
  // nullopt if they never opened.
  std::optional<double> vent_latency_ms(double crossing_wall_ms) const;
  // Moments in [from, to] at which the compressor ran (volts > 0): the start of each run, or
  // `from` when it was running already.
  std::vector<double> compressor_runs(double from_wall_ms, double to_wall_ms) const;
  // The largest rise of either air-spring's true gauge pressure between truth samples inside
  // [from, to] (0 when none).
  double max_gauge_rise_kpa(double from_wall_ms, double to_wall_ms) const;
  // The newest truth sample at or before wall_ms.
  std::optional<TruthSample> truth_at(double wall_ms) const;
};

}  // namespace cabin_sim
