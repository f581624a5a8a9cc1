#include "hub_core/compliance.hpp"

#include <algorithm>

namespace cabin_hub {

ComplianceTracker::ComplianceTracker(ComplianceConfig config) : config_(config) {}

void ComplianceTracker::expect_seat(std::string_view seat_id) {
  if (seat_id.empty()) return;
  if (seats_.find(seat_id) == seats_.end()) seats_.emplace(std::string(seat_id), Track{});
}

void ComplianceTracker::on_lockout(std::uint32_t seq, bool active, TimeMs now_ms) {
  if (have_order_ && seq <= seq_) return;
  have_order_ = true;
  seq_ = seq;
  active_ = active;
  since_ms_ = now_ms;
  for (auto& [id, track] : seats_) {
    track.acked_at_ms.reset();
    // A seat that already reported this seq (its status overtook the hub's own bookkeeping)
    // acknowledged it at that status's receive time, counted from now.
    if (track.last_status_ms && track.last.acked_lockout_seq >= seq_ &&
        (!active_ || track.last.compressor_off)) {
      track.acked_at_ms = now_ms;
    }
  }
}

void ComplianceTracker::on_status(const SeatLockoutStatus& status, TimeMs now_ms) {
  if (status.seat_id.empty()) return;
  auto it = seats_.find(status.seat_id);
  if (it == seats_.end()) it = seats_.emplace(status.seat_id, Track{}).first;
  Track& track = it->second;
  track.last_status_ms = now_ms;
  track.last = status;
  const bool acknowledges = status.acked_lockout_seq >= seq_ && (!active_ || status.compressor_off);
  if (acknowledges && !track.acked_at_ms) track.acked_at_ms = now_ms;
}

SeatCompliance ComplianceTracker::evaluate(const std::string& id, const Track& track,
                                           TimeMs now_ms) const {
  SeatCompliance c;
  c.seat_id = id;
  c.never_heard = !track.last_status_ms;
  c.silent = c.never_heard || now_ms - *track.last_status_ms > config_.silent_after_ms;
  if (!c.never_heard) {
    const SeatLockoutStatus& s = track.last;
    c.acknowledged = s.acked_lockout_seq >= seq_ && (!active_ || s.compressor_off);
    c.compliant = c.acknowledged && (!active_ || s.lockout_compliant);
  }
  // A silent seat's last word may be stale: it is not counted as compliant.
  if (c.silent) c.compliant = false;
  if (!c.compliant) c.pending_ms = std::max<TimeMs>(0, now_ms - since_ms_);
  if (track.acked_at_ms) c.ack_latency_ms = *track.acked_at_ms - since_ms_;
  return c;
}

std::vector<SeatCompliance> ComplianceTracker::seats(TimeMs now_ms) const {
  std::vector<SeatCompliance> out;
  out.reserve(seats_.size());
  for (const auto& [id, track] : seats_) out.push_back(evaluate(id, track, now_ms));
  return out;
}

ComplianceReport ComplianceTracker::report(TimeMs now_ms) const {
  ComplianceReport r;
  r.lockout_seq = seq_;
  r.lockout_active = active_;
  for (SeatCompliance& c : seats(now_ms)) {
    ++r.seats;
    if (c.acknowledged && !c.silent) ++r.acknowledged;
    if (c.silent) r.silent.push_back(c.seat_id);
    if (c.compliant) {
      ++r.compliant;
    } else {
      r.longest_pending_ms = std::max(r.longest_pending_ms, c.pending_ms);
      r.pending.push_back(std::move(c));
    }
  }
  std::stable_sort(
      r.pending.begin(), r.pending.end(),
      [](const SeatCompliance& a, const SeatCompliance& b) { return a.pending_ms > b.pending_ms; });
  return r;
}

}  // namespace cabin_hub
