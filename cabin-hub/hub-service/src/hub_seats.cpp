// The seat registry: which seats exist (heard now, or on an earlier flight: the seats table),
// their order, the checks a seat's status passes, and seats gone silent.
#include <utility>

#include "common/numbers.hpp"
#include "hub_service/hub_service.hpp"
#include "internal/shared.hpp"

namespace cabin_hub {
namespace {

using Level = LogEvent::Level;

// Row number and letter of a valid seat id ("12C" -> 12, 'C'); ids that are not seat ids sort
// last, as text.
std::pair<long, std::string_view> seat_key(std::string_view id) {
  std::size_t digits = 0;
  while (digits < id.size() && id[digits] >= '0' && id[digits] <= '9') ++digits;
  if (digits == 0 || digits > 6) return {1'000'000, id};
  return {common::parse_number<long>(id.substr(0, digits)).value_or(0), id.substr(digits)};
}

}  // namespace

bool Hub::SeatOrder::operator()(std::string_view a, std::string_view b) const {
  return seat_key(a) < seat_key(b);
}

bool Hub::known_seat(std::string_view seat_id) const {
  return seats_.find(seat_id) != seats_.end() || seats_in_db_.count(seat_id) > 0;
}

// The seats table keeps last_seen_ms; it is rewritten at most every seat_seen_write_ms, not on
// every status.
Hub::SeatEntry& Hub::register_seat(const std::string& seat_id, TimeMs now_ms) {
  auto it = seats_.find(seat_id);
  if (it == seats_.end()) {
    it = seats_.emplace(seat_id, SeatEntry{}).first;
    log(Level::kInfo, "seat_registered",
        {{"seat", seat_id}, {"known_before", seats_in_db_.count(seat_id) > 0}});
    writes_.push_back(SeatWrite{seat_id, now_ms});
    it->second.stored_seen_ms = now_ms;
  } else if (now_ms - it->second.stored_seen_ms >= config_.seat_seen_write_ms) {
    // A refresh of last_seen_ms may be dropped when the queue is long; the first row may not
    // (a record's foreign key), and there is at most one per seat of the seat map.
    if (take_own_write("seat_seen", {{"seat", seat_id}, {"seen_ms", now_ms}})) {
      writes_.push_back(SeatWrite{seat_id, now_ms});
    }
    it->second.stored_seen_ms = now_ms;
  }
  return it->second;
}

// A seat outside the configured seat map is never registered: a message from one is a finding
// (the first few ids logged, every message counted), whatever it says.
bool Hub::outside_seat_map(const std::string& seat_id, std::string_view type) {
  if (seat_map_.empty() || seat_map_.count(seat_id) > 0) return false;
  ++counters_.unknown_seat;
  constexpr std::size_t kMaxLoggedUnknownSeats = 64;
  if (unknown_seats_.size() < kMaxLoggedUnknownSeats && unknown_seats_.insert(seat_id).second) {
    log(Level::kWarn, "unknown_seat",
        {{"seat", seat_id},
         {"type", type},
         {"why", "not in the seat map: not registered, its messages are dropped"}});
  }
  return true;
}

std::optional<Reply> Hub::check_seat(std::string_view seat_id) const {
  if (storage::Status s = storage::validate_seat_id(seat_id); !s.ok()) {
    return detail::failure(RequestError::kBadRequest, s.error().message);
  }
  if (!known_seat(seat_id)) {
    return detail::failure(RequestError::kUnknownSeat,
                           "unknown seat " + std::string(seat_id) +
                               ": no status or record from it has ever reached the hub");
  }
  return std::nullopt;
}

HubOutput Hub::on_seat_status(const cabin::SeatStatus& status, TimeMs now_ms) {
  HubOutput out;
  ++counters_.statuses;
  if (std::string why = detail::why_unusable(status, "SeatStatus"); !why.empty()) {
    reject(std::move(why), now_ms);
    return out;
  }
  const std::string id = status.seat_id().to_string();
  if (outside_seat_map(id, "SeatStatus")) return out;
  SeatEntry& seat = register_seat(id, now_ms);
  if (seat.silent_logged) log(Level::kInfo, "seat_heard_again", {{"seat", id}});
  seat.silent_logged = false;
  seat.last = status;
  seat.last_ms = now_ms;
  compliance_.on_status(
      {id, status.acked_lockout_seq(), status.compressor_off(), status.lockout_compliant()},
      now_ms);
  if (status.seat_cabin_pressure_valid()) {
    (void)aggregator_.add_reading(id, status.seat_cabin_pressure_kpa(), now_ms);
  }
  resend_profile_if_restarted(seat, id, status, now_ms, out);
  note_lockout_ack(seat, id, status, now_ms);
  check_lockout_complied(now_ms);
  flush(now_ms, out, false);
  maybe_publish(now_ms, out);
  return out;
}

// Logged once per silence; the next status logs seat_heard_again.
void Hub::check_silence(TimeMs now_ms) {
  for (auto& [id, seat] : seats_) {
    if (!seat.last || seat.silent_logged) continue;
    if (now_ms - seat.last_ms > config_.compliance.silent_after_ms) {
      seat.silent_logged = true;
      log(Level::kWarn, "seat_silent", {{"seat", id}, {"silent_ms", now_ms - seat.last_ms}});
    }
  }
}

}  // namespace cabin_hub
