// The cabin's pressure from all seats' sensors: the estimate, a latched depressurization (with
// its emergency lockout) and its reset, and findings for seats whose sensor drifts.
#include <algorithm>
#include <utility>

#include "hub_service/hub_service.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using Level = LogEvent::Level;
using detail::failure;
using detail::kHubActor;

// A drift episode becomes a failed finding in the seat's maintenance history; its id names the
// seat and the episode's first off reading.
storage::StoredRecord drift_record(const DriftFinding& f, double threshold_kpa) {
  storage::StoredRecord r;
  r.record_id = "hub-drift-" + f.seat_id + "-" + std::to_string(f.since_ms);
  r.seat_id = f.seat_id;
  r.kind = storage::MaintenanceKind::kFinding;
  r.started_ms = f.since_ms;
  r.finished_ms = std::max(f.since_ms, f.reported_ms);
  r.passed = false;
  r.summary = "cabin-pressure sensor drifts: " + std::to_string(f.offset_kpa) +
              " kPa from the cabin median for " +
              std::to_string((r.finished_ms - r.started_ms) / 1000) + " s";
  r.details_json = nlohmann::json{
      {"offset_kpa", f.offset_kpa},
      {"threshold_kpa", threshold_kpa},
      {"since_ms",
       f.since_ms}}.dump();
  r.duration_ms = r.finished_ms - r.started_ms;
  return r;
}

}  // namespace

void Hub::aggregate(TimeMs now_ms) {
  estimate_ = aggregator_.update(now_ms);
  if (estimate_.valid) detect_depressurization(now_ms);
  queue_drift_findings();
}

void Hub::detect_depressurization(TimeMs now_ms) {
  const bool was = depressurization_.state().latched;
  const DepressurizationState& d = depressurization_.update(estimate_.altitude_ft, now_ms);
  if (was || !d.latched) return;
  log(Level::kError, "depressurization",
      {{"cause", to_string(d.cause)},
       {"altitude_ft", d.altitude_ft},
       {"climb_fpm", d.climb_rate_fpm},
       {"pressure_kpa", estimate_.pressure_kpa}});
  audit(now_ms, kHubActor, storage::audit_kind::kFinding, std::nullopt,
        {{"depressurization", to_string(d.cause)},
         {"altitude_ft", d.altitude_ft},
         {"climb_fpm", d.climb_rate_fpm},
         {"pressure_kpa", estimate_.pressure_kpa}});
  if (config_.depressurization_lockout && fsm_.crew_demand() != LockoutReason::kEmergency) {
    const std::uint32_t seq = fsm_.lockout().seq;
    (void)fsm_.crew_lockout(LockoutReason::kEmergency, now_ms);
    if (fsm_.lockout().seq != seq) lockout_changed(kHubActor, now_ms);
  }
}

// Stored like a seat's own record, but not acknowledged (no seat sent it); a seat never heard
// of has no row its record could refer to.
void Hub::queue_drift_findings() {
  for (const DriftFinding& f : aggregator_.take_findings()) {
    storage::StoredRecord r = drift_record(f, config_.pressure.drift_threshold_kpa);
    log(Level::kWarn, "drift_finding",
        {{"seat", f.seat_id}, {"offset_kpa", f.offset_kpa}, {"record_id", r.record_id}});
    if (known_seat(f.seat_id)) writes_.push_back(RecordWrite{std::move(r), false});
  }
}

Reply Hub::reset_depressurization(std::string_view actor, TimeMs now_ms) {
  if (!depressurization_.state().latched) {
    return failure(RequestError::kRefused, "no depressurization is latched");
  }
  if (Outcome o = depressurization_.reset(now_ms); !o) {
    return failure(RequestError::kRefused, o.error);
  }
  Reply reply;
  audit(now_ms, actor, storage::audit_kind::kAck, std::nullopt, {{"depressurization", "reset"}});
  log(Level::kInfo, "depressurization_reset", {{"by", std::string(actor)}});
  reply.result = {{"depressurized", false}};
  if (fsm_.crew_demand() == LockoutReason::kEmergency) {
    reply.result["note"] = "the emergency lockout stays until `lockout off`";
  }
  flush(now_ms, reply.output, false);
  maybe_publish(now_ms, reply.output);
  return reply;
}

}  // namespace cabin_hub
