#include "hub_runtime/hub_log.hpp"

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <utility>

namespace cabin_hub {

using nlohmann::json;

HubLog::HubLog(const std::string& level)
    : logger_(std::make_shared<spdlog::logger>("cabin-hub",
                                               std::make_shared<spdlog::sinks::stderr_sink_mt>())) {
  // The event's own JSON follows "event": the name, then its fields.
  logger_->set_pattern(R"({"ts":"%Y-%m-%dT%H:%M:%S.%eZ","level":"%l","event":%v})",
                       spdlog::pattern_time_type::utc);
  logger_->set_level(spdlog::level::from_str(level));
  logger_->flush_on(spdlog::level::debug);
}

void HubLog::write(const LogEvent& e) const {
  std::string line = json(e.event).dump();
  if (e.fields.is_object() && !e.fields.empty()) {
    // Invalid UTF-8 in a field (a seat's text) is replaced, never a reason to lose the line.
    const std::string fields = e.fields.dump(-1, ' ', false, json::error_handler_t::replace);
    line += "," + fields.substr(1, fields.size() - 2);
  }
  switch (e.level) {
    case LogEvent::Level::kDebug:
      logger_->debug("{}", line);
      break;
    case LogEvent::Level::kInfo:
      logger_->info("{}", line);
      break;
    case LogEvent::Level::kWarn:
      logger_->warn("{}", line);
      break;
    case LogEvent::Level::kError:
      logger_->error("{}", line);
      break;
  }
}

void HubLog::event(LogEvent::Level level, std::string name, json fields) const {
  write(LogEvent{level, std::move(name), std::move(fields)});
}

LogSink HubLog::sink() const {
  return [this](const LogEvent& e) { write(e); };
}

}  // namespace cabin_hub
