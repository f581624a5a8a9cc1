// A seat's maintenance records and calibration sets: queued for the database as they arrive,
// acknowledged once stored (or refused for good), and a seat's latest set sent back on request.
#include <utility>

#include "hub_service/hub_service.hpp"
#include "internal/names.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;
using detail::kHubActor;

storage::StoredRecord to_storage(const cabin::MaintenanceRecord& record) {
  storage::StoredRecord r;
  r.record_id = record.record_id().to_string();
  r.seat_id = record.seat_id().to_string();
  r.kind = detail::to_storage(record.kind());
  r.started_ms = record.started_ms();
  r.finished_ms = record.finished_ms();
  r.passed = record.passed();
  r.summary = record.summary().to_string();
  r.details_json = record.details_json().to_string();
  if (r.details_json.empty()) r.details_json = "{}";
  r.duration_ms = record.duration_ms();
  return r;
}

storage::StoredCalibrationSet to_storage(const cabin::CalibrationSetMsg& set) {
  storage::StoredCalibrationSet s;
  s.set_id = set.set_id().to_string();
  s.seat_id = set.seat_id().to_string();
  s.format_version = set.format_version();
  s.mat_name = set.mat_name().to_string();
  s.created_ms = set.created_ms();
  s.calibration_json = set.calibration_json().to_string();
  return s;
}

cabin::CalibrationRestore none_restored(const cabin::CalibrationRequest& request, TimeMs now_ms) {
  cabin::CalibrationRestore r;
  r.seat_id(request.seat_id().to_string());
  r.request_id(request.request_id());
  r.hub_time_ms(now_ms);
  r.found(false);
  return r;
}

// The answer to a request, from the latest stored set of `owner` ("seat 12C", "unit SU-7") or
// kNotFound; why_not says why no set is in it.
cabin::CalibrationRestore restore_of(const cabin::CalibrationRequest& request,
                                     const storage::Result<storage::StoredCalibrationSet>& latest,
                                     const std::string& owner, TimeMs now_ms,
                                     std::string& why_not) {
  cabin::CalibrationRestore r = none_restored(request, now_ms);
  if (!latest.ok()) {
    why_not = latest.code() == storage::ErrorCode::kNotFound
                  ? "no calibration set stored for " + owner
                  : latest.error().message;
  } else if (latest->calibration_json.size() >= cabin::CALIBRATION_JSON_MAX) {
    why_not = "stored set version " + std::to_string(latest->version) + " has " +
              std::to_string(latest->calibration_json.size()) +
              " bytes, too large for CALIBRATION_JSON_MAX";
  } else {
    r.found(true);
    r.set_id(latest->set_id);
    r.version(static_cast<std::uint32_t>(latest->version));
    r.format_version(static_cast<std::uint16_t>(latest->format_version));
    r.mat_name(latest->mat_name);
    r.created_ms(latest->created_ms);
    r.received_ms(latest->received_ms);
    r.calibration_json(latest->calibration_json);
  }
  r.message(why_not.substr(0, cabin::MESSAGE_MAX));
  if (std::string bad = proto::validate(r); !bad.empty()) {
    // A stored set this build cannot vouch for (written by another tool): say so, send none.
    why_not = "stored set not sent: " + bad;
    r = none_restored(request, now_ms);
    r.message(why_not.substr(0, cabin::MESSAGE_MAX));
  }
  return r;
}

}  // namespace

HubOutput Hub::on_maintenance_record(const cabin::MaintenanceRecord& record, TimeMs now_ms) {
  HubOutput out;
  ++counters_.records;
  if (std::string why = detail::why_unusable(record, "MaintenanceRecord"); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  if (outside_seat_map(record.seat_id().to_string(), "MaintenanceRecord")) return out;
  if (!take_seat_write(record.record_id().to_string(), "record", now_ms)) return out;
  register_seat(record.seat_id().to_string(), now_ms);  // a record may precede the first status
  writes_.push_back(RecordWrite{to_storage(record), true});
  flush(now_ms, out, false);
  return out;
}

HubOutput Hub::on_calibration_set(const cabin::CalibrationSetMsg& set, TimeMs now_ms) {
  HubOutput out;
  ++counters_.calibrations;
  if (std::string why = detail::why_unusable(set, "CalibrationSetMsg"); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  if (outside_seat_map(set.seat_id().to_string(), "CalibrationSetMsg")) return out;
  if (set.set_id().to_string().find('/') != std::string::npos) {
    // "<aircraft>/<set_id>" is the id of a set brought from another aircraft (import_calibration).
    reject("CalibrationSetMsg " + set.set_id().to_string() +
               ": a seat's set id holds no '/' (reserved for sets from other aircraft)",
           now_ms);
    return out;
  }
  if (!take_seat_write(set.set_id().to_string(), "calibration set", now_ms)) return out;
  register_seat(set.seat_id().to_string(), now_ms);  // queued first: the set's foreign key
  writes_.push_back(CalibrationWrite{to_storage(set), set.record_id().to_string()});
  flush(now_ms, out, false);
  return out;
}

HubOutput Hub::on_calibration_request(const cabin::CalibrationRequest& request, TimeMs now_ms) {
  HubOutput out;
  if (std::string why = detail::why_unusable(request, "CalibrationRequest"); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  const std::string id = request.seat_id().to_string();
  if (outside_seat_map(id, "CalibrationRequest")) return out;
  const auto unit = units_.find(id);
  const std::string owner = unit != units_.end() ? "unit " + unit->second : "seat " + id;
  storage::Result<storage::StoredCalibrationSet> latest = set_to_restore(id);
  if (latest.ok() && unit == units_.end() && !latest->unit_serial.empty()) {
    // Measured on a named unit, and this seat's unit is not known (yet: its SeatUnit may arrive
    // after the request; or never: its configuration names none). The seat asks again.
    log(Level::kWarn, "calibration_request_waits_for_unit",
        {{"seat", id},
         {"request_id", request.request_id().to_string()},
         {"set_unit", latest->unit_serial},
         {"why", "the seat's latest set was measured on unit " + latest->unit_serial +
                     " and the seat has not said which unit it is; unanswered until it does "
                     "(its configuration's unit_serial)"}});
    return out;
  }
  ++counters_.calibration_requests;
  const bool none_stored = !latest.ok() && latest.code() == storage::ErrorCode::kNotFound;
  if (!latest.ok() && !none_stored) {
    // Locked or unreadable now is not "nothing stored": leave the request unanswered, and the
    // seat asks again (backing off to 30 s) instead of settling on its factory default.
    log(Level::kWarn, "calibration_request_unanswered",
        {{"seat", id},
         {"request_id", request.request_id().to_string()},
         {"error", latest.error().message}});
    return out;
  }
  std::string why_not;
  cabin::CalibrationRestore r = restore_of(request, latest, owner, now_ms, why_not);
  if (none_stored && unit == units_.end()) answered_without_unit_.insert_or_assign(id, request);
  if (r.found()) ++counters_.calibrations_restored;
  log(r.found() || none_stored ? Level::kInfo : Level::kError,
      r.found() ? "calibration_restore" : "calibration_restore_none",
      {{"seat", id},
       {"request_id", request.request_id().to_string()},
       {"seat_mat", request.mat_name().to_string()},
       {"from", owner},
       {"set_id", r.set_id().to_string()},
       {"version", r.version()},
       {"why_not", why_not}});
  out.calibration_restores.push_back(std::move(r));
  return out;
}

// Stored (kInserted) or stored before (kDuplicate): acknowledged as stored. Refused (a conflict:
// the same id with other content; or invalid): acknowledged as not stored, so the seat stops
// resending; a conflict is audited as a finding. A storage fault acknowledges nothing: the
// write stays queued and the seat keeps its copy. Drift findings are the hub's own: no ack.
Hub::Kept Hub::apply_record(const RecordWrite& write, TimeMs now_ms, HubOutput& out) {
  const storage::StoredRecord& r = write.record;
  storage::Result<storage::InsertOutcome> stored = store_.record_maintenance(r);
  if (!stored.ok() && detail::storage_fault(stored.code())) return stored.error();
  cabin::MaintenanceAck ack;
  ack.seat_id(r.seat_id);
  ack.record_id(r.record_id);
  ack.hub_time_ms(now_ms);
  if (stored.ok()) {
    const bool inserted = *stored == storage::InsertOutcome::kInserted;
    ++(inserted ? counters_.records_stored : counters_.records_duplicate);
    log(Level::kInfo, inserted ? "record_stored" : "record_duplicate",
        {{"seat", r.seat_id}, {"record_id", r.record_id}, {"kind", storage::to_string(r.kind)}});
    ack.stored(true);
    ack.message(inserted ? "stored" : "already stored");
  } else {
    ++counters_.records_refused;
    write_failed("record " + r.record_id, stored.error());
    ack.stored(false);
    ack.message(stored.error().message.substr(0, cabin::MESSAGE_MAX));
    if (stored.code() == storage::ErrorCode::kConflict) {
      audit(now_ms, kHubActor, storage::audit_kind::kFinding, r.seat_id,
            {{"record_id", r.record_id}, {"conflict", stored.error().message}});
    }
  }
  if (write.from_seat) out.acks.push_back(std::move(ack));
  return std::nullopt;
}

// Stored (a new version, or a resend of a stored one): acknowledged as stored with its version.
// The same id with other content, or a set the store refuses: acknowledged as not stored, so the
// seat drops it (resending cannot help); a conflict is audited as a finding.
Hub::Kept Hub::apply_calibration(const CalibrationWrite& write, TimeMs now_ms, HubOutput& out) {
  const storage::StoredCalibrationSet& set = write.set;
  storage::Result<storage::CalibrationSaved> saved = store_.save_calibration(set);
  if (!saved.ok() && detail::storage_fault(saved.code())) return saved.error();
  if (!write.imported_by.empty()) return imported_calibration(write, saved, now_ms);
  cabin::CalibrationAck ack;
  ack.seat_id(set.seat_id);
  ack.set_id(set.set_id);
  ack.hub_time_ms(now_ms);
  if (saved.ok()) {
    const bool inserted = saved->outcome == storage::InsertOutcome::kInserted;
    ++(inserted ? counters_.calibrations_stored : counters_.calibrations_duplicate);
    log(Level::kInfo, inserted ? "calibration_stored" : "calibration_duplicate",
        {{"seat", set.seat_id},
         {"set_id", set.set_id},
         {"version", saved->version},
         {"record_id", write.record_id}});
    if (inserted) {
      audit(now_ms, "seat:" + set.seat_id, storage::audit_kind::kCalibration, set.seat_id,
            {{"set_id", set.set_id},
             {"version", saved->version},
             {"record_id", write.record_id},
             {"mat", set.mat_name},
             {"created_ms", set.created_ms}});
    }
    ack.stored(true);
    ack.version(static_cast<std::uint32_t>(saved->version));
    ack.message(inserted ? "stored" : "already stored");
  } else {
    ++counters_.calibrations_refused;
    ++counters_.write_failures;
    log(Level::kError, "calibration_refused",
        {{"seat", set.seat_id},
         {"set_id", set.set_id},
         {"code", storage::to_string(saved.code())},
         {"error", saved.error().message}});
    ack.stored(false);
    ack.version(0);
    ack.message(saved.error().message.substr(0, cabin::MESSAGE_MAX));
    if (saved.code() == storage::ErrorCode::kConflict) {
      audit(now_ms, kHubActor, storage::audit_kind::kFinding, set.seat_id,
            {{"set_id", set.set_id}, {"conflict", saved.error().message}});
    }
  }
  out.calibration_acks.push_back(std::move(ack));
  return std::nullopt;
}

// A set brought from another aircraft: audited as a calibration of the seat it now sits at, with
// where it was measured; no seat is waiting for an acknowledgement.
Hub::Kept Hub::imported_calibration(const CalibrationWrite& write,
                                    const storage::Result<storage::CalibrationSaved>& saved,
                                    TimeMs now_ms) {
  const storage::StoredCalibrationSet& set = write.set;
  if (!saved.ok()) {
    ++counters_.calibrations_refused;
    write_failed("imported calibration set " + set.set_id, saved.error());
    if (saved.code() == storage::ErrorCode::kConflict) {
      audit(now_ms, write.imported_by, storage::audit_kind::kFinding, set.seat_id,
            {{"set_id", set.set_id}, {"conflict", saved.error().message}});
    }
    return std::nullopt;
  }
  const bool inserted = saved->outcome == storage::InsertOutcome::kInserted;
  ++(inserted ? counters_.calibrations_stored : counters_.calibrations_duplicate);
  log(Level::kInfo, inserted ? "calibration_imported" : "calibration_duplicate",
      {{"seat", set.seat_id},
       {"set_id", set.set_id},
       {"version", saved->version},
       {"from", write.origin}});
  if (inserted) {
    audit(now_ms, write.imported_by, storage::audit_kind::kCalibration, set.seat_id,
          {{"set_id", set.set_id},
           {"version", saved->version},
           {"mat", set.mat_name},
           {"created_ms", set.created_ms},
           {"unit", set.unit_serial.empty() ? json(nullptr) : json(set.unit_serial)},
           {"imported_from", write.origin}});
  }
  return std::nullopt;
}

}  // namespace cabin_hub
