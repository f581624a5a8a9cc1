// Which seats have obeyed the current lockout order, and for how long the others have been
// pending. Pure: the hub feeds it the lockout it broadcasts and every seat status it receives,
// with the hub's receive time (never the seat's clock, which may be skewed).
//
// For the current lockout seq a seat is
//   acknowledged  when its acked_lockout_seq >= seq and, while the lockout is active, its
//                 compressor is off;
//   compliant     when acknowledged and, while active, physically compliant (air-springs at the
//                 take-off/landing state, lockout_compliant in its status);
//   silent        when no status arrived within silent_after_ms (or never, for an expected seat).
// A released lockout (active = false) only needs acknowledging.
//
//   cabin_hub::ComplianceTracker tracker;
//   tracker.expect_seat("12C");
//   tracker.on_lockout(state.seq, state.active, now_ms);
//   tracker.on_status({"12C", 7, true, true}, now_ms);
//   cabin_hub::ComplianceReport r = tracker.report(now_ms);  // r.pending: seats still to comply
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hub_core/types.hpp"

namespace cabin_hub {

struct ComplianceConfig {
  TimeMs silent_after_ms = 3000;  // no status for this long -> silent
};

// What the tracker needs from a seat's status.
struct SeatLockoutStatus {
  std::string seat_id;
  std::uint32_t acked_lockout_seq = 0;
  bool compressor_off = false;
  bool lockout_compliant = false;
};

struct SeatCompliance {
  std::string seat_id;
  bool acknowledged = false;
  bool compliant = false;
  bool silent = false;
  bool never_heard = false;
  TimeMs pending_ms = 0;  // now - lockout start, while not compliant; 0 once compliant
  // Receive time of the first status that acknowledged the order, minus its start.
  std::optional<TimeMs> ack_latency_ms;
};

struct ComplianceReport {
  std::uint32_t lockout_seq = 0;
  bool lockout_active = false;
  std::size_t seats = 0;
  std::size_t acknowledged = 0;
  std::size_t compliant = 0;
  std::vector<SeatCompliance> pending;  // not compliant (includes silent seats), longest first
  std::vector<std::string> silent;      // sorted by seat id
  TimeMs longest_pending_ms = 0;
  bool all_compliant() const { return pending.empty() && seats > 0; }
};

class ComplianceTracker {
 public:
  explicit ComplianceTracker(ComplianceConfig config = {});

  // A seat the cabin layout says exists; it is silent until its first status.
  void expect_seat(std::string_view seat_id);
  // A new lockout order (ignored if seq is not newer than the current one).
  void on_lockout(std::uint32_t seq, bool active, TimeMs now_ms);
  // A seat status received at now_ms; unknown seats are added.
  void on_status(const SeatLockoutStatus& status, TimeMs now_ms);
  ComplianceReport report(TimeMs now_ms) const;
  // The full per-seat view, sorted by seat id.
  std::vector<SeatCompliance> seats(TimeMs now_ms) const;

 private:
  struct Track {
    std::optional<TimeMs> last_status_ms;
    SeatLockoutStatus last;
    std::optional<TimeMs> acked_at_ms;  // for the current seq
  };
  SeatCompliance evaluate(const std::string& id, const Track& track, TimeMs now_ms) const;
  ComplianceConfig config_;
  bool have_order_ = false;
  std::uint32_t seq_ = 0;
  bool active_ = false;
  TimeMs since_ms_ = 0;
  std::map<std::string, Track, std::less<>> seats_;
};

}  // namespace cabin_hub
