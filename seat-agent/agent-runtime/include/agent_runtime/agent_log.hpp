// Structured logs on spdlog, to stderr: one JSON object per line (or one text line) with ts
// (UTC, ms), level, seat, event and the event's fields, e.g.
//   {"ts":"2025-01-01T10:00:00.123Z","level":"warn","seat":"12C","event":"safety",
//    "from":"normal","to":"stale_data","faults":"stale_mat","cause":"no mat frame for 240 ms"}
// Nothing is logged per frame at info level.
//
//   seat_agent::AgentLog log("12C", config.logging);
//   log.write(event);                                         // from SeatAgent's EventSink
//   log.write(EventLevel::kInfo, "start", {{"device", path}});
#pragma once

#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "agent/agent.hpp"
#include "agent/agent_config.hpp"

namespace spdlog {
class logger;
}

namespace seat_agent {

class AgentLog {
 public:
  AgentLog(std::string seat_id, LoggingConfig config);
  ~AgentLog();
  AgentLog(const AgentLog&) = delete;
  AgentLog& operator=(const AgentLog&) = delete;

  void write(const AgentEvent& event);
  void write(EventLevel level, std::string name,
             std::vector<std::pair<std::string, FieldValue>> fields);
  void set_seat(std::string seat_id) { seat_ = std::move(seat_id); }
  void flush();

 private:
  std::string seat_;
  LoggingConfig config_;
  std::shared_ptr<spdlog::logger> logger_;
};

}  // namespace seat_agent
