// The cabin-panel process's log: JSON Lines on stderr, one object per event, flushed at once,
// the same shape as the hub's ({"ts":"2026-12-18T07:40:00.000Z","level":"info","event":...}).
// Every login, refused login and action carries the user, so the panel's log and the hub's
// audit ("panel:<user>") tell who did what. Safe from several threads.
//
//   cabin_panel::PanelLog log;
//   log.event("info", "login", {{"user", "fa2"}, {"remote", "10.0.0.7"}});
#pragma once

#include <mutex>
#include <nlohmann/json.hpp>
#include <string>

namespace cabin_panel {

class PanelLog {
 public:
  void event(const std::string& level, const std::string& name,
             nlohmann::json fields = nlohmann::json::object());

 private:
  std::mutex mutex_;
};

}  // namespace cabin_panel
