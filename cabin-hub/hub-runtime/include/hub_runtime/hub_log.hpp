// The cabin-hub process's log: JSON Lines on stderr, one object per event,
// {"ts":"2024-05-01T12:00:00.000Z","level":"info","event":"ready",<the event's fields>}, each
// line flushed at once so a crash loses none. The Hub's LogEvents and the process's own events
// (ready, db_unusable, stopped, ...) go through it; Fast DDS threads may log at the same time.
//
//   cabin_hub::HubLog log("info");  // debug, info, warn or error
//   log.event(cabin_hub::LogEvent::Level::kInfo, "ready", {{"domain", 3}});
//   cabin_hub::Hub hub(config, store, now_ms, log.sink());
#pragma once

#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "hub_service/hub_service.hpp"

namespace spdlog {
class logger;
}

namespace cabin_hub {

class HubLog {
 public:
  // Events below `level` are dropped.
  explicit HubLog(const std::string& level);

  void write(const LogEvent& event) const;
  void event(LogEvent::Level level, std::string name,
             nlohmann::json fields = nlohmann::json::object()) const;
  // For Hub: writes to this log, which must outlive it.
  LogSink sink() const;

 private:
  std::shared_ptr<spdlog::logger> logger_;
};

}  // namespace cabin_hub
