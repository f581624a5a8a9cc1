#include "cabin_panel/panel_log.hpp"

#include <cstdio>

#include "storage/time_text.hpp"

namespace cabin_panel {

void PanelLog::event(const std::string& level, const std::string& name, nlohmann::json fields) {
  nlohmann::json line = {
      {"ts", storage::format_utc_ms(storage::system_now_ms())}, {"level", level}, {"event", name}};
  if (fields.is_object()) line.update(fields);
  const std::string text = line.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  const std::lock_guard lock(mutex_);
  std::fprintf(stderr, "%s\n", text.c_str());
  std::fflush(stderr);
}

}  // namespace cabin_panel
