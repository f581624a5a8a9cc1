// The hub's alarms: raised with a cause, cleared when it is gone, each change logged once; the
// CabinState carries their bits (hub_cabin_state.cpp), the status document their causes.
#include "hub_service/hub_service.hpp"

namespace cabin_hub {

using Level = LogEvent::Level;

std::string_view alarm_name(std::uint32_t bit) {
  switch (bit) {
    case cabin::HUB_ALARM_STORAGE:
      return "storage";
    case cabin::HUB_ALARM_WRITE_QUEUE:
      return "write_queue";
    case cabin::HUB_ALARM_STATE_FILE:
      return "state_file";
    default:
      return "unknown";
  }
}

void Hub::raise_alarm(std::uint32_t bit, std::string cause, TimeMs now_ms) {
  auto [it, raised] = alarms_.try_emplace(bit, HubAlarm{bit, cause, now_ms});
  if (raised) {
    log(Level::kError, "alarm_raised", {{"alarm", alarm_name(bit)}, {"cause", cause}});
  } else {
    it->second.cause = std::move(cause);
  }
}

void Hub::clear_alarm(std::uint32_t bit, TimeMs now_ms) {
  const auto it = alarms_.find(bit);
  if (it == alarms_.end()) return;
  log(Level::kInfo, "alarm_cleared",
      {{"alarm", alarm_name(bit)}, {"raised_for_ms", now_ms - it->second.since_ms}});
  alarms_.erase(it);
}

std::uint32_t Hub::alarm_bits() const {
  std::uint32_t bits = 0;
  for (const auto& [bit, alarm] : alarms_) bits |= bit;
  return bits;
}

}  // namespace cabin_hub
