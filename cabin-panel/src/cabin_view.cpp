#include "cabin_panel/cabin_view.hpp"

#include <map>

namespace cabin_panel {

using nlohmann::json;

namespace {

// Fields of a hub seat that change at every status (ages): left out so that an unchanged cabin
// gives an unchanged view and the live stream sends nothing.
constexpr const char* kVolatileSeatFields[] = {"last_heard_ms_ago"};

json panel_seat(const json& hub_seat, bool lockout_active) {
  json s = hub_seat;
  for (const char* f : kVolatileSeatFields) s.erase(f);
  const auto [row, letter] = split_seat_id(hub_seat.at("seat").get<std::string>());
  s["row"] = row;
  s["letter"] = letter;
  if (!s.contains("mode")) s["mode"] = "unheard";
  s["state"] = seat_state(hub_seat, lockout_active);
  return s;
}

json unknown_seat(const std::string& id) {
  const auto [row, letter] = split_seat_id(id);
  return {
      {"seat", id}, {"row", row}, {"letter", letter}, {"mode", "unknown"}, {"state", "unknown"}};
}

}  // namespace

std::string seat_state(const json& hub_seat, bool lockout_active) {
  if (!hub_seat.is_object() || !hub_seat.contains("seat")) return "unknown";
  if (!hub_seat.value("heard", false)) return "unheard";
  if (hub_seat.value("silent", false)) return "silent";
  const json faults = hub_seat.value("faults", json::array());
  const json latched = hub_seat.value("latched_faults", json::array());
  if (!faults.empty() || !latched.empty()) return "fault";
  if (hub_seat.value("drifting", false)) return "drifting";
  if (lockout_active && !hub_seat.value("compliant", false)) return "pending";
  return "ok";
}

std::vector<std::string> status_seats(const json& status) {
  std::vector<std::string> out;
  for (const json& s : status.value("seats", json::array())) {
    if (s.contains("seat") && s["seat"].is_string()) out.push_back(s["seat"].get<std::string>());
  }
  return out;
}

json cabin_view(const json& status, const SeatLayout& layout, const json& alarms) {
  const json lockout = status.value("lockout", json::object());
  const bool lockout_active = lockout.value("active", false);
  const json hub_seats = status.value("seats", json::array());  // by_id points into it
  std::map<std::string, const json*> by_id;
  for (const json& s : hub_seats) {
    if (s.contains("seat") && s["seat"].is_string()) by_id[s["seat"].get<std::string>()] = &s;
  }
  json seats = json::array();
  for (const std::string& id : layout.seats) {
    const auto it = by_id.find(id);
    seats.push_back(it == by_id.end() ? unknown_seat(id) : panel_seat(*it->second, lockout_active));
  }
  return {{"hub", {{"reachable", true}}},
          {"hub_time_ms", status.value("hub_time_ms", 0)},
          {"phase", status.value("phase", std::string("unknown"))},
          {"phase_since_ms", status.value("phase_since_ms", 0)},
          {"lockout", lockout},
          {"cabin", status.value("cabin", json::object())},
          {"hub_alarms", status.value("alarms", json::array())},
          {"layout", to_json(layout)},
          {"seats", seats},
          {"alarms", alarms}};
}

json unreachable_view(std::string_view why, const SeatLayout& layout, const json& alarms) {
  json seats = json::array();
  for (const std::string& id : layout.seats) seats.push_back(unknown_seat(id));
  return {{"hub", {{"reachable", false}, {"error", std::string(why)}}},
          {"phase", "unknown"},
          {"lockout", json::object()},
          {"cabin", json::object()},
          {"hub_alarms", json::array()},
          {"layout", to_json(layout)},
          {"seats", seats},
          {"alarms", alarms}};
}

std::optional<json> seat_detail(const json& status, std::string_view seat_id) {
  const bool lockout_active = status.value("lockout", json::object()).value("active", false);
  for (const json& s : status.value("seats", json::array())) {
    if (s.value("seat", std::string()) == seat_id) {
      json out = panel_seat(s, lockout_active);
      if (s.contains("last_heard_ms_ago")) out["last_heard_ms_ago"] = s["last_heard_ms_ago"];
      return out;
    }
  }
  return std::nullopt;
}

}  // namespace cabin_panel
