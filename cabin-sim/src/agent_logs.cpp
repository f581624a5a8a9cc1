#include "agent_logs.hpp"

#include <sstream>

#include "cabin_records.hpp"

namespace cabin_sim::detail {
namespace {

constexpr std::size_t kMaxSafetyTransitions = 40;

// Calls f(event) for each line of the text that holds "event":"<name>" and parses as an object.
template <typename F>
void for_each_event(const std::string& log_text, const std::string& name, F&& f) {
  const std::string marker = "\"event\":\"" + name + "\"";
  std::istringstream lines(log_text);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(marker) == std::string::npos) continue;
    const json e = json::parse(line, nullptr, false);
    if (!e.is_object()) continue;
    if (!f(e)) return;
  }
}

}  // namespace

std::string agent_log_path(const std::string& dir, const std::string& seat_id, int start) {
  return dir + "/seat-" + seat_id + ".agent-" + std::to_string(start) + ".log";
}

void add_ack_timings(const std::string& log_text, const std::string& seat_id, AckTimings& out) {
  for_each_event(log_text, "lockout_ack", [&](const json& e) {
    if (auto t = parse_ack_timing(e.value("message", ""))) {
      out.emplace(std::pair{seat_id, t->seq}, *t);
    }
    return true;
  });
}

std::optional<VentTiming> vent_timing_after(const std::string& log_text, double crossing_wall_ms) {
  constexpr double kSensorAheadMs = 1000;  // noise: the seat's reading can cross first
  std::optional<VentTiming> found;
  for_each_event(log_text, "safe_state_command", [&](const json& e) {
    const std::optional<VentTiming> t = parse_vent_timing(e.value("message", ""));
    if (t && t->state == "depressurized" &&
        t->frame_read_wall_ms >= crossing_wall_ms - kSensorAheadMs) {
      found = t;
      return false;
    }
    return true;
  });
  return found;
}

void add_safety_transitions(const std::string& log_text, int agent_start, ojson& out) {
  if (out.size() >= kMaxSafetyTransitions) return;
  for_each_event(log_text, "safety", [&](const json& e) {
    out.push_back({{"agent_start", agent_start},
                   {"ts", e.value("ts", "")},
                   {"to", e.value("to", "")},
                   {"cause", e.value("cause", "")}});
    return out.size() < kMaxSafetyTransitions;
  });
}

}  // namespace cabin_sim::detail
