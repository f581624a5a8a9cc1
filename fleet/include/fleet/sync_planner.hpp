// The aircraft's side of the gate link, pure: which batch to send next, given what the ground
// has confirmed (docs/fleet.md "The gate link"). No I/O and no clock of its own: the uplink
// (fleet/uplink.hpp) feeds it the batches it cut, the replies, the failures and the time.
//
//   fleet::SyncPlanner planner(state);        // as loaded from the uplink's state file
//   planner.add(std::move(items));            // numbered next_seq, next_seq + 1, ...
//   if (const fleet::Batch* b = planner.next_to_send(now_ms)) send(*b);
//   planner.on_reply(reply, now_ms);          // forgets batches 1..confirmed_seq
//   planner.on_failure(now_ms);               // resend from confirmed_seq + 1, after a backoff
//
// Batches are kept until the ground confirms them: a batch the ground stored but whose reply was
// lost is sent again and comes back as duplicates, confirmed. A reply whose confirmed_seq is
// below its own batch (the ground lacks earlier ones: a database restored from a backup) sends
// again from confirmed_seq + 1.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include "fleet/batch_json.hpp"
#include "fleet/items.hpp"

namespace fleet {

// How far the uplink has read the hub's tables; each mark is the highest row taken.
struct CabinMarks {
  std::int64_t record_rowid = 0;
  std::int64_t calibration_rowid = 0;
  std::int64_t audit_id = 0;
  // seat_installations: the highest installation_id sent, and those sent while open (to_ms
  // NULL), whose end the hub writes later into the same row: each read looks at them again, and
  // one that has ended goes as a removal and leaves the list. At most one per seat and unit.
  std::int64_t installation_id = 0;
  std::vector<std::int64_t> open_installations{};  // sorted
  friend bool operator==(const CabinMarks&, const CabinMarks&) = default;
};

struct UplinkState {
  std::string aircraft_id{};
  CabinMarks marks{};
  std::int64_t next_seq = 1;                // the number the next batch cut gets
  std::int64_t confirmed_seq = 0;           // the ground has all of 1..confirmed_seq
  std::map<std::int64_t, Batch> pending{};  // cut, not yet confirmed, by batch_seq
};

// The state file's text and back; kInvalidArgument naming the field.
std::string state_to_json(const UplinkState& state);
Result<UplinkState> state_from_json(std::string_view text);

struct BackoffPolicy {
  std::int64_t first_ms = 500;
  std::int64_t max_ms = 60'000;
};

// `items` cut into batches of at most max_items items (kinds in batch order), unnumbered.
std::vector<Batch> cut_batches(const Batch& items, std::size_t max_items);

class SyncPlanner {
 public:
  explicit SyncPlanner(UplinkState state, BackoffPolicy backoff = {});

  // Numbers `batch` next_seq and keeps it until confirmed. An empty batch is not kept.
  void add(Batch batch);
  // The batch to send now; nullptr when none is pending or a backoff runs until later.
  const Batch* next_to_send(std::int64_t now_ms) const;
  void on_reply(const BatchReply& reply, std::int64_t now_ms);
  // The link failed (cut, refused, timed out): back off, then send from confirmed_seq + 1.
  void on_failure(std::int64_t now_ms);

  const UplinkState& state() const { return state_; }
  UplinkState& mutable_state() { return state_; }
  std::size_t pending_batches() const { return state_.pending.size(); }
  std::int64_t retry_at_ms() const { return retry_at_ms_; }
  int failures_in_a_row() const { return failures_; }

 private:
  UplinkState state_;
  BackoffPolicy backoff_;
  std::int64_t cursor_seq_ = 1;  // the next to send
  std::int64_t retry_at_ms_ = 0;
  int failures_ = 0;
};

}  // namespace fleet
