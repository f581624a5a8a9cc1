#include "cabin_panel/alarm_book.hpp"

#include <algorithm>

namespace cabin_panel {

using nlohmann::json;

void AlarmBook::update(const json& status, std::int64_t now_ms) {
  std::map<std::string, Cause> causes;
  const json cabin = status.value("cabin", json::object());
  if (cabin.value("depressurized", false)) {
    causes["depressurization"] = {
        "depressurization", "",
        "cabin depressurization (" + cabin.value("depressurization_cause", std::string("?")) + ")"};
  }
  for (const json& a : status.value("alarms", json::array())) {
    const std::string name = a.value("alarm", std::string("?"));
    causes["hub-" + name] = {"hub_alarm", "",
                             "hub alarm " + name + ": " + a.value("cause", std::string())};
  }
  for (const json& s : status.value("seats", json::array())) {
    const std::string seat = s.value("seat", std::string());
    if (s.value("heard", false) && s.value("silent", false)) {
      causes["silent-" + seat] = {"silent", seat, "seat " + seat + " is silent"};
    }
    if (s.value("drifting", false)) {
      causes["drift-" + seat] = {"drift", seat,
                                 "seat " + seat + ": cabin-pressure sensor drifting"};
    }
  }
  apply(causes, {}, now_ms);
}

void AlarmBook::hub_unreachable(std::string_view why, std::int64_t now_ms) {
  std::map<std::string, Cause> causes;
  causes["hub"] = {"hub_unreachable", "", "the hub does not answer: " + std::string(why)};
  std::set<std::string> keep;  // what the hub last showed stays as it was
  for (const Alarm& a : alarms_) {
    if (a.active && a.key != "hub") keep.insert(a.key);
  }
  apply(causes, keep, now_ms);
}

void AlarmBook::apply(const std::map<std::string, Cause>& causes, const std::set<std::string>& keep,
                      std::int64_t now_ms) {
  for (Alarm& a : alarms_) {
    if (a.active && !causes.contains(a.key) && !keep.contains(a.key)) {
      a.active = false;
      a.cleared_ms = now_ms;
    }
  }
  for (const auto& [key, cause] : causes) {
    const auto open = std::find_if(alarms_.begin(), alarms_.end(), [&](const Alarm& a) {
      return a.key == key && (a.active || !a.acknowledged);
    });
    if (open != alarms_.end()) {
      // Back before anyone saw it had gone: the same episode, so a flapping seat adds nothing.
      open->active = true;
      continue;
    }
    Alarm a;
    a.key = key;
    a.id = key + "-" + std::to_string(++episodes_[key]);
    a.kind = cause.kind;
    a.seat = cause.seat;
    a.text = cause.text;
    a.raised_ms = now_ms;
    alarms_.push_back(std::move(a));
  }
  // Over and acknowledged: off the panel.
  std::erase_if(alarms_, [](const Alarm& a) { return !a.active && a.acknowledged; });
}

AckResult AlarmBook::acknowledge(std::string_view id, const std::string& user,
                                 std::int64_t now_ms) {
  const auto it =
      std::find_if(alarms_.begin(), alarms_.end(), [&](const Alarm& a) { return a.id == id; });
  if (it == alarms_.end()) return AckResult::kUnknown;
  if (it->acknowledged) return AckResult::kAlready;
  it->acknowledged = true;
  it->acknowledged_by = user;
  it->acknowledged_ms = now_ms;
  if (!it->active) alarms_.erase(it);
  return AckResult::kAcknowledged;
}

json AlarmBook::to_json() const {
  json out = json::array();
  for (const Alarm& a : alarms_) {
    json j = {{"id", a.id},         {"kind", a.kind},
              {"text", a.text},     {"raised_ms", a.raised_ms},
              {"active", a.active}, {"acknowledged", a.acknowledged}};
    if (!a.seat.empty()) j["seat"] = a.seat;
    if (!a.active) j["cleared_ms"] = a.cleared_ms;
    if (a.acknowledged) {
      j["acknowledged_by"] = a.acknowledged_by;
      j["acknowledged_ms"] = a.acknowledged_ms;
    }
    out.push_back(std::move(j));
  }
  return out;
}

}  // namespace cabin_panel
