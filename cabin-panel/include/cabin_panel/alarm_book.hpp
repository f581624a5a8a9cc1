// The panel's alarms: raised from the hub's status (depressurization, the hub's own alarms such
// as storage, a seat that went silent, a drifting seat's cabin-pressure sensor, the hub not
// answering), they stay on the panel until someone acknowledges them, even after the cause has
// gone; one acknowledged while its cause lasts stays, marked, until the cause goes. Each episode
// has its own id ("silent-14C-3"). Fed by values and a clock, no I/O.
//
//   cabin_panel::AlarmBook alarms;
//   alarms.update(status, now_ms);          // or alarms.hub_unreachable(why, now_ms)
//   alarms.acknowledge("silent-14C-3", "fa2", now_ms);
#pragma once

#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <vector>

namespace cabin_panel {

struct Alarm {
  std::string id;    // "<key>-<episode>"
  std::string key;   // "depressurization", "hub-storage", "silent-14C", "drift-14C", "hub"
  std::string kind;  // depressurization, hub_alarm, silent, drift, hub_unreachable
  std::string seat;  // empty for the cabin's
  std::string text;
  std::int64_t raised_ms = 0;
  bool active = true;
  std::int64_t cleared_ms = 0;
  bool acknowledged = false;
  std::string acknowledged_by;
  std::int64_t acknowledged_ms = 0;
};

enum class AckResult : std::uint8_t { kAcknowledged, kAlready, kUnknown };

class AlarmBook {
 public:
  // Raises what the status shows and clears what it no longer shows.
  void update(const nlohmann::json& status, std::int64_t now_ms);
  // The hub did not answer: its own alarm; everything else stays as it was.
  void hub_unreachable(std::string_view why, std::int64_t now_ms);
  AckResult acknowledge(std::string_view id, const std::string& user, std::int64_t now_ms);

  const std::vector<Alarm>& alarms() const { return alarms_; }  // oldest first
  nlohmann::json to_json() const;

 private:
  struct Cause {
    std::string kind;
    std::string seat;
    std::string text;
  };
  void apply(const std::map<std::string, Cause>& causes, const std::set<std::string>& keep,
             std::int64_t now_ms);
  std::vector<Alarm> alarms_;
  std::map<std::string, std::uint64_t> episodes_;
};

}  // namespace cabin_panel
