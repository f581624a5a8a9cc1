// The database writes, in one ordered queue: seats, records, calibration sets, profiles and audit
// entries. A busy database leaves the write at the front, retried with a doubling back-off, so
// nothing is lost or reordered; any other error drops that one write (logged, counted).
#include <algorithm>
#include <utility>

#include "hub_service/hub_service.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using nlohmann::json;
using Level = LogEvent::Level;
using detail::retryable;

constexpr std::string_view kUnknownMat = "unknown";  // SeatStatus carries no mat name
constexpr std::size_t kQueueWarnSize = 1000;         // queued writes worth a warning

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
  writes_.push_back(std::move(e));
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
    Write write = std::move(writes_.front());
    writes_.pop_front();
    if (!apply(write, now_ms, out)) {
      writes_.push_front(std::move(write));
      ++counters_.write_retries;
      backoff_ms_ =
          backoff_ms_ == 0 ? config_.retry_min_ms : std::min(2 * backoff_ms_, config_.retry_max_ms);
      retry_at_ms_ = now_ms + backoff_ms_;
      log(Level::kWarn, "db_busy", {{"queued", writes_.size()}, {"retry_in_ms", backoff_ms_}});
      if (writes_.size() > kQueueWarnSize) {
        log(Level::kError, "db_queue_long", {{"queued", writes_.size()}});
      }
      return;
    }
    backoff_ms_ = 0;
  }
}

bool Hub::apply(const Write& write, TimeMs now_ms, HubOutput& out) {
  if (auto* seat = std::get_if<SeatWrite>(&write)) return apply_seat(*seat);
  if (auto* record = std::get_if<RecordWrite>(&write)) return apply_record(*record, now_ms, out);
  if (auto* profile = std::get_if<storage::Profile>(&write)) return apply_profile(*profile);
  if (auto* set = std::get_if<CalibrationWrite>(&write))
    return apply_calibration(*set, now_ms, out);
  return apply_audit(std::get<storage::AuditEntry>(write));
}

void Hub::write_failed(const std::string& what, const storage::Error& error) {
  ++counters_.write_failures;
  log(Level::kError, "db_write_failed",
      {{"what", what}, {"code", storage::to_string(error.code)}, {"error", error.message}});
}

bool Hub::apply_seat(const SeatWrite& write) {
  storage::Status s = store_.upsert_seat(write.seat_id, kUnknownMat, write.seen_ms);
  if (!s.ok() && retryable(s.code())) return false;
  if (!s.ok()) {
    write_failed("seat " + write.seat_id, s.error());
  } else {
    seats_in_db_.insert(write.seat_id);
  }
  return true;
}

bool Hub::apply_profile(const storage::Profile& profile) {
  storage::Result<storage::ProfileWrite> put = store_.put_profile(profile);
  if (!put.ok() && retryable(put.code())) return false;
  if (!put.ok()) {
    write_failed("profile " + profile.passenger_id, put.error());
  } else {
    log(Level::kInfo, "profile_written",
        {{"passenger", profile.passenger_id}, {"write", storage::to_string(*put)}});
  }
  return true;
}

bool Hub::apply_audit(const storage::AuditEntry& entry) {
  storage::Result<std::int64_t> appended = store_.append_audit(entry);
  if (!appended.ok() && retryable(appended.code())) return false;
  if (!appended.ok()) write_failed("audit " + entry.kind, appended.error());
  return true;
}

}  // namespace cabin_hub
