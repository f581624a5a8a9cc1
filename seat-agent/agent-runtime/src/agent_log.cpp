#include "agent_runtime/agent_log.hpp"

#include <spdlog/sinks/stdout_sinks.h>
#include <spdlog/spdlog.h>

#include <nlohmann/json.hpp>

namespace seat_agent {
namespace {

spdlog::level::level_enum spd_level(EventLevel level) {
  switch (level) {
    case EventLevel::kDebug:
      return spdlog::level::debug;
    case EventLevel::kInfo:
      return spdlog::level::info;
    case EventLevel::kWarn:
      return spdlog::level::warn;
    case EventLevel::kError:
      return spdlog::level::err;
  }
  return spdlog::level::info;
}

spdlog::level::level_enum spd_level(LogLevel level) {
  switch (level) {
    case LogLevel::kDebug:
      return spdlog::level::debug;
    case LogLevel::kInfo:
      return spdlog::level::info;
    case LogLevel::kWarn:
      return spdlog::level::warn;
    case LogLevel::kError:
      return spdlog::level::err;
  }
  return spdlog::level::info;
}

const char* level_name(EventLevel level) {
  switch (level) {
    case EventLevel::kDebug:
      return "debug";
    case EventLevel::kInfo:
      return "info";
    case EventLevel::kWarn:
      return "warn";
    case EventLevel::kError:
      return "error";
  }
  return "info";
}

nlohmann::ordered_json to_json(const FieldValue& value) {
  return std::visit([](const auto& v) { return nlohmann::ordered_json(v); }, value);
}

std::string to_text(const FieldValue& value) {
  if (const auto* s = std::get_if<std::string>(&value)) {
    // Quote values with spaces so a line splits back into key=value pairs.
    return s->find_first_of(" \"=") == std::string::npos && !s->empty() ? *s
                                                                        : nlohmann::json(*s).dump();
  }
  return to_json(value).dump();
}

}  // namespace

AgentLog::AgentLog(std::string seat_id, LoggingConfig config)
    : seat_(std::move(seat_id)), config_(config) {
  // Single-threaded sink: the agent logs from the io_context's thread only. Not registered in
  // spdlog's global registry, so several agents in one test process do not collide.
  auto sink = std::make_shared<spdlog::sinks::stderr_sink_st>();
  logger_ = std::make_shared<spdlog::logger>("seat-agent", std::move(sink));
  // The JSON line starts with ts; the rest of the object comes from write().
  logger_->set_pattern(config_.format == LogFormat::kJson ? R"({"ts":"%Y-%m-%dT%H:%M:%S.%eZ",%v)"
                                                          : "%Y-%m-%dT%H:%M:%S.%eZ %v",
                       spdlog::pattern_time_type::utc);
  logger_->set_level(spd_level(config_.level));
  logger_->flush_on(spdlog::level::debug);
}

AgentLog::~AgentLog() { flush(); }

void AgentLog::flush() {
  if (logger_) logger_->flush();
}

void AgentLog::write(const AgentEvent& event) {
  const auto level = spd_level(event.level);
  if (!logger_->should_log(level)) return;
  std::string line;
  if (config_.format == LogFormat::kJson) {
    nlohmann::ordered_json j;
    j["level"] = level_name(event.level);
    j["seat"] = seat_;
    j["event"] = event.name;
    for (const auto& [key, value] : event.fields) {
      // A field never overwrites the record's own keys.
      const bool reserved = key == "ts" || key == "level" || key == "seat" || key == "event";
      j[reserved ? key + "_" : key] = to_json(value);
    }
    line = j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    line.erase(0, 1);  // the pattern already opened the object
  } else {
    line = std::string(level_name(event.level)) + " " + seat_ + " " + event.name;
    for (const auto& [key, value] : event.fields) line += " " + key + "=" + to_text(value);
  }
  logger_->log(level, "{}", line);
}

void AgentLog::write(EventLevel level, std::string name,
                     std::vector<std::pair<std::string, FieldValue>> fields) {
  write(AgentEvent{0, level, std::move(name), std::move(fields)});
}

}  // namespace seat_agent
