// The database writes, in one ordered queue: seats, records, calibration sets, profiles, seat-unit
// installations and audit entries. A write the storage cannot take now (busy, disk full, read-only,
// damaged: a storage fault) stays at the front, retried with a doubling back-off, so nothing is
// lost or reordered; a busy database raises the storage alarm after storage.alarm_after_ms, any
// other fault at once. A write refused for its own fault is dropped (logged, counted). The queue is
// bounded: beyond max_queued_writes a seat's record is left with the seat, which sends it again.
#include <algorithm>
#include <utility>

#include "hub_service/hub_service.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;
using detail::storage_fault;

constexpr std::string_view kUnknownMat = "unknown";  // SeatStatus carries no mat name

bool busy(storage::ErrorCode code) {
  return code == storage::ErrorCode::kBusy || code == storage::ErrorCode::kLocked;
}

}  // namespace

void Hub::audit(TimeMs now_ms, std::string_view actor, std::string_view kind,
                std::optional<std::string> seat_id, json detail) {
  storage::AuditEntry e;
  e.time_ms = now_ms;
  e.actor = std::string(actor);
  e.kind = std::string(kind);
  e.seat_id = std::move(seat_id);
  if (!caller_.is_null() && detail.is_object()) detail["peer"] = caller_;
  e.detail = detail.dump();
  if (!take_own_write("audit", {{"actor", e.actor}, {"kind", e.kind}, {"detail", e.detail}})) {
    return;
  }
  writes_.push_back(std::move(e));
}

bool Hub::take_seat_write(const std::string& id, std::string_view what, TimeMs now_ms) {
  if (queued_seat_writes_.count(id) > 0) return false;  // a resend of one waiting its turn
  if (writes_.size() >= config_.max_queued_writes) {
    ++counters_.records_deferred;
    if (alarms_.count(cabin::HUB_ALARM_WRITE_QUEUE) == 0) {
      log(Level::kError, "write_queue_full",
          {{"queued", writes_.size()}, {"deferred", std::string(what) + " " + id}});
    }
    raise_alarm(cabin::HUB_ALARM_WRITE_QUEUE,
                std::to_string(writes_.size()) + " writes queued; seats keep their records",
                now_ms);
    return false;
  }
  queued_seat_writes_.insert(id);
  return true;
}

// Dropped only where memory would otherwise grow without bound; the log line keeps the content.
bool Hub::take_own_write(std::string_view what, const json& content) {
  if (writes_.size() < 2 * config_.max_queued_writes) return true;
  ++counters_.writes_dropped;
  log(Level::kError, "write_dropped", {{"what", what}, {"content", content}});
  return false;
}

bool Hub::flush_now(TimeMs now_ms, HubOutput& out) {
  flush(now_ms, out, true);
  return writes_.empty();
}

HubOutput Hub::write_queued(TimeMs now_ms) {
  HubOutput out;
  write_pending(now_ms, out, false);
  return out;
}

void Hub::flush(TimeMs now_ms, HubOutput& out, bool ignore_backoff) {
  if (config_.write_behind && !ignore_backoff) return;  // the process calls write_queued()
  write_pending(now_ms, out, ignore_backoff);
}

void Hub::write_pending(TimeMs now_ms, HubOutput& out, bool ignore_backoff) {
  if (!ignore_backoff && now_ms < retry_at_ms_) return;
  while (!writes_.empty()) {
    if (Kept kept = apply(writes_.front(), now_ms, out)) {
      write_kept(*kept, now_ms);
      return;
    }
    if (const auto* record = std::get_if<RecordWrite>(&writes_.front())) {
      queued_seat_writes_.erase(record->record.record_id);
    } else if (const auto* set = std::get_if<CalibrationWrite>(&writes_.front())) {
      queued_seat_writes_.erase(set->set.set_id);
    }
    writes_.pop_front();
    backoff_ms_ = 0;
    if (failing_since_ms_) {
      log(Level::kInfo, "storage_recovered",
          {{"failing_for_ms", now_ms - *failing_since_ms_}, {"queued", writes_.size()}});
      failing_since_ms_.reset();
      clear_alarm(cabin::HUB_ALARM_STORAGE, now_ms);
    }
  }
  if (writes_.size() < config_.max_queued_writes / 2) {
    clear_alarm(cabin::HUB_ALARM_WRITE_QUEUE, now_ms);
  }
}

void Hub::write_kept(const storage::Error& error, TimeMs now_ms) {
  ++counters_.write_retries;
  if (!failing_since_ms_) failing_since_ms_ = now_ms;
  backoff_ms_ =
      backoff_ms_ == 0 ? config_.retry_min_ms : std::min(2 * backoff_ms_, config_.retry_max_ms);
  retry_at_ms_ = now_ms + backoff_ms_;
  const bool only_busy = busy(error.code);
  log(only_busy ? Level::kWarn : Level::kError, only_busy ? "db_busy" : "db_write_kept",
      {{"code", storage::to_string(error.code)},
       {"error", error.message},
       {"queued", writes_.size()},
       {"retry_in_ms", backoff_ms_}});
  if (!only_busy || now_ms - *failing_since_ms_ >= config_.storage_alarm_after_ms) {
    raise_alarm(cabin::HUB_ALARM_STORAGE,
                std::string(storage::to_string(error.code)) + ": " + error.message, now_ms);
  }
}

Hub::Kept Hub::apply(const Write& write, TimeMs now_ms, HubOutput& out) {
  if (auto* seat = std::get_if<SeatWrite>(&write)) return apply_seat(*seat);
  if (auto* record = std::get_if<RecordWrite>(&write)) return apply_record(*record, now_ms, out);
  if (auto* profile = std::get_if<storage::Profile>(&write)) return apply_profile(*profile);
  if (auto* set = std::get_if<CalibrationWrite>(&write))
    return apply_calibration(*set, now_ms, out);
  if (auto* install = std::get_if<InstallWrite>(&write)) return apply_install(*install, now_ms);
  if (auto* erasure = std::get_if<ErasureWrite>(&write)) return apply_erasure(*erasure);
  return apply_audit(std::get<storage::AuditEntry>(write));
}

void Hub::write_failed(const std::string& what, const storage::Error& error) {
  ++counters_.write_failures;
  log(Level::kError, "db_write_failed",
      {{"what", what}, {"code", storage::to_string(error.code)}, {"error", error.message}});
}

Hub::Kept Hub::apply_seat(const SeatWrite& write) {
  storage::Status s = store_.upsert_seat(write.seat_id, kUnknownMat, write.seen_ms);
  if (!s.ok() && storage_fault(s.code())) return s.error();
  if (!s.ok()) {
    write_failed("seat " + write.seat_id, s.error());
  } else {
    seats_in_db_.insert(write.seat_id);
  }
  return std::nullopt;
}

Hub::Kept Hub::apply_erasure(const ErasureWrite& write) {
  storage::Result<bool> erased = store_.erase_profile(write.passenger_id);
  if (!erased.ok() && storage_fault(erased.code())) return erased.error();
  if (!erased.ok()) write_failed("erasure " + write.passenger_id, erased.error());
  return std::nullopt;
}

Hub::Kept Hub::apply_profile(const storage::Profile& profile) {
  storage::Result<storage::ProfileWrite> put = store_.put_profile(profile);
  if (!put.ok() && storage_fault(put.code())) return put.error();
  if (!put.ok()) {
    write_failed("profile " + profile.passenger_id, put.error());
  } else {
    log(Level::kInfo, "profile_written",
        {{"passenger", profile.passenger_id}, {"write", storage::to_string(*put)}});
  }
  return std::nullopt;
}

Hub::Kept Hub::apply_audit(const storage::AuditEntry& entry) {
  storage::Result<std::int64_t> appended = store_.append_audit(entry);
  if (!appended.ok() && storage_fault(appended.code())) return appended.error();
  if (!appended.ok()) write_failed("audit " + entry.kind, appended.error());
  return std::nullopt;
}

}  // namespace cabin_hub
