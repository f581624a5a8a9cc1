#include "cabin_sim/board_events.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <sstream>

namespace cabin_sim {
namespace {
constexpr std::uint8_t kVentBoth = (1u << 3) | (1u << 4);  // firmware_bridge::kValveVent1 | 2
}

BoardTimeline BoardTimeline::parse(const std::string& text) {
  using nlohmann::json;
  BoardTimeline t;
  std::istringstream lines(text);
  std::string line;
  while (std::getline(lines, line)) {
    if (line.empty()) continue;
    const json j = json::parse(line, nullptr, false);
    // A process killed mid-line leaves a partial last line: counted, not fatal.
    if (!j.is_object() || !j.contains("wall_ms") || !j["wall_ms"].is_number() ||
        !j.contains("event") || !j["event"].is_string()) {
      ++t.malformed_lines;
      continue;
    }
    const double wall = j["wall_ms"].get<double>();
    const std::string event = j["event"].get<std::string>();
    try {
      if (event == "start") {
        t.start_wall_ms = wall;
      } else if (event == "actuators") {
        t.changes.push_back({wall, j.at("valves").get<std::uint8_t>(), j.at("volts").get<int>()});
      } else if (event == "cabin_below_threshold") {
        t.crossings.push_back(wall);
      } else if (event == "truth") {
        TruthSample s;
        s.wall_ms = wall;
        s.cabin_kpa = j.at("cabin_kpa").get<double>();
        s.gauge_kpa = {j.at("gauge_kpa").at(0).get<double>(),
                       j.at("gauge_kpa").at(1).get<double>()};
        s.occupied = j.at("occupied").get<bool>();
        s.brd_pct = j.at("brd_pct").get<double>();
        s.frames_sent = j.at("frames_sent").get<std::uint64_t>();
        s.frames_sent_commanded = j.value("frames_sent_commanded", std::uint64_t{0});
        t.truth.push_back(s);
      } else if (event == "stop") {
        t.final_frames_sent = j.at("frames_sent").get<std::uint64_t>();
        t.final_frames_sent_commanded = j.value("frames_sent_commanded", std::uint64_t{0});
      }
    } catch (const json::exception&) {
      ++t.malformed_lines;
    }
  }
  const auto by_time = [](const auto& a, const auto& b) { return a.wall_ms < b.wall_ms; };
  std::stable_sort(t.changes.begin(), t.changes.end(), by_time);
  std::stable_sort(t.truth.begin(), t.truth.end(), by_time);
  std::sort(t.crossings.begin(), t.crossings.end());
  return t;
}

ActuatorChange BoardTimeline::at(double wall_ms) const {
  ActuatorChange state{wall_ms, 0, 0};
  for (const ActuatorChange& c : changes) {
    if (c.wall_ms > wall_ms) break;
    state = c;
  }
  return state;
}

std::optional<double> BoardTimeline::vent_latency_ms(double crossing_wall_ms) const {
  if ((at(crossing_wall_ms).valves & kVentBoth) == kVentBoth) return 0.0;
  for (const ActuatorChange& c : changes) {
    if (c.wall_ms > crossing_wall_ms && (c.valves & kVentBoth) == kVentBoth) {
      return c.wall_ms - crossing_wall_ms;
    }
  }
  return std::nullopt;
}

std::vector<double> BoardTimeline::compressor_runs(double from_wall_ms, double to_wall_ms) const {
  std::vector<double> runs;
  if (at(from_wall_ms).volts > 0) runs.push_back(from_wall_ms);
  int volts_before = at(from_wall_ms).volts;
  for (const ActuatorChange& c : changes) {
    if (c.wall_ms <= from_wall_ms) continue;
    if (c.wall_ms > to_wall_ms) break;
    if (c.volts > 0 && volts_before == 0) runs.push_back(c.wall_ms);
    volts_before = c.volts;
  }
  return runs;
}

double BoardTimeline::max_gauge_rise_kpa(double from_wall_ms, double to_wall_ms) const {
  double rise = 0;
  const TruthSample* previous = nullptr;
  for (const TruthSample& s : truth) {
    if (s.wall_ms < from_wall_ms) continue;
    if (s.wall_ms > to_wall_ms) break;
    if (previous != nullptr) {
      for (std::size_t k = 0; k < 2; ++k) {
        rise = std::max(rise, s.gauge_kpa[k] - previous->gauge_kpa[k]);
      }
    }
    previous = &s;
  }
  return rise;
}

std::optional<TruthSample> BoardTimeline::truth_at(double wall_ms) const {
  std::optional<TruthSample> out;
  for (const TruthSample& s : truth) {
    if (s.wall_ms > wall_ms) break;
    out = s;
  }
  return out;
}

}  // namespace cabin_sim
