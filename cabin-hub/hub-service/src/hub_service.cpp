// The hub's frame: construction, its log, rejected messages, the periodic tick, and the small
// helpers every other part uses (internal/shared.hpp).
#include "hub_service/hub_service.hpp"

#include <utility>

#include "internal/shared.hpp"

namespace cabin_hub {

using nlohmann::json;
using Level = LogEvent::Level;

namespace detail {

Reply failure(RequestError error, std::string message) {
  Reply r;
  r.error = error;
  r.message = std::move(message);
  return r;
}

bool storage_fault(storage::ErrorCode code) {
  using storage::ErrorCode;
  switch (code) {
    case ErrorCode::kBusy:
    case ErrorCode::kLocked:
    case ErrorCode::kIo:
    case ErrorCode::kCorrupt:
    case ErrorCode::kSchemaTooNew:
    case ErrorCode::kSchemaTooOld:
    case ErrorCode::kInternal:
      return true;
    case ErrorCode::kConstraint:
    case ErrorCode::kNotFound:
    case ErrorCode::kInvalidArgument:
    case ErrorCode::kDuplicate:
    case ErrorCode::kConflict:
      return false;
  }
  return true;  // an unknown code: keep the write
}

}  // namespace detail

Hub::Hub(HubConfig config, storage::CabinStore& store, TimeMs now_ms, LogSink log)
    : config_(std::move(config)),
      store_(store),
      log_(std::move(log)),
      boot_ms_(now_ms),
      fsm_(config_.phases, FlightPhase::kBoarding, now_ms),
      compliance_(config_.compliance),
      aggregator_(config_.pressure),
      depressurization_(config_.depressurization),
      seat_map_(config_.seats.begin(), config_.seats.end()) {}

void Hub::log(Level level, std::string event, json fields) const {
  if (!log_) return;
  if (!fields.is_object()) fields = json::object();
  log_(LogEvent{level, std::move(event), std::move(fields)});
}

bool Hub::reject(std::string why, TimeMs /*now_ms*/) {
  ++counters_.rejected;
  log(Level::kWarn, "message_rejected", {{"why", why}, {"rejected", counters_.rejected}});
  counters_.last_rejection = std::move(why);
  return false;
}

HubOutput Hub::tick(TimeMs now_ms) {
  HubOutput out;
  flush(now_ms, out, false);
  if (!last_aggregate_ms_ || now_ms - *last_aggregate_ms_ >= config_.state_period_ms) {
    last_aggregate_ms_ = now_ms;
    aggregate(now_ms);
    check_silence(now_ms);
    flush(now_ms, out, false);
  }
  if (!last_state_ms_ || now_ms - *last_state_ms_ >= config_.state_period_ms) {
    out.states.push_back(make_state(now_ms));
  } else {
    maybe_publish(now_ms, out);
  }
  return out;
}

}  // namespace cabin_hub
