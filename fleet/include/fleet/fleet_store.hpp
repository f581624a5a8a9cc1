// The fleet's database on the ground: every aircraft's maintenance history, calibration sets,
// findings, cabin audit trail, passengers' per-flight profile contributions and the seat units'
// installations, in PostgreSQL (schema and rules: docs/fleet.md). Any number of fleet servers
// may ingest into the same database at once, each with its own FleetStore (one connection).
//
//   auto store = fleet::FleetStore::open("host=/run/postgresql dbname=fleet");  // + migrates
//   if (!store.ok()) { log(store.error().message); return; }
//   auto report = store->ingest(batch);  // one transaction: all of the batch or none of it
//   if (report.ok()) confirm(batch.aircraft_id, report->confirmed_seq);
//   auto profile = store->profile("p-7f3a");  // merged from every flight's contribution
//
// Exactly once: an item resent with the same id and content is a duplicate (counted, nothing
// written); with other content a conflict, kept in ingest_conflicts for review while the stored
// item stays as it was. A serialization failure or deadlock is retried a bounded number of times
// (StoreOptions::max_attempts); kUnreachable leaves nothing written, and the sender resends.
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "fleet/content.hpp"
#include "fleet/ingest_plan.hpp"
#include "fleet/items.hpp"
#include "fleet/pg.hpp"
#include "fleet/profile_merge.hpp"
#include "fleet/result.hpp"

namespace fleet {

struct StoreOptions {
  int connect_timeout_s = 5;
  int max_attempts = 5;  // of one ingest, on serialization failure or deadlock
  // The ground's clock (UTC ms) for received_ms; tests pass a fixed one. Empty: the system's.
  std::function<TimeMs()> now_ms{};
};

struct IngestReport {
  std::string aircraft_id{};
  std::int64_t batch_seq = 0;
  IngestCounts counts{};
  std::vector<ItemOutcome> outcomes{};  // one per item, in fleet::canonical_items order
  bool batch_was_new = false;           // false: this batch number had been stored before
  std::int64_t confirmed_seq = 0;       // the aircraft's last confirmed batch after this one
  int attempts = 1;
};

struct SyncState {
  std::string aircraft_id{};
  std::int64_t confirmed_seq = 0;  // batches 1..confirmed_seq are all stored
  std::int64_t highest_seq = 0;    // the highest stored, perhaps past a gap
  TimeMs updated_ms = 0;
};

struct Conflict {
  std::int64_t conflict_id = 0;
  ItemKind kind = ItemKind::kRecord;
  std::string key{};
  std::string stored_sha256{};
  std::string received_sha256{};
  std::string received_content{};  // the resent item, canonical JSON
  std::string aircraft_id{};
  std::int64_t batch_seq = 0;
  TimeMs received_ms = 0;
};

class FleetStore {
 public:
  // Connects and migrates to the latest schema.
  static Result<FleetStore> open(const std::string& conninfo, const StoreOptions& options = {});

  Result<IngestReport> ingest(const Batch& batch);

  Result<SyncState> sync_state(std::string_view aircraft_id);
  Result<std::vector<Conflict>> conflicts(int limit = 1000);  // oldest first
  Result<MergedProfile> profile(std::string_view passenger_id);
  Result<MaintenanceRecord> maintenance_record(std::string_view record_id);
  Result<std::string> ledger_sha256(ItemKind kind, std::string_view key);
  // Rows in each item table (every kind present, zero included).
  Result<std::map<ItemKind, std::int64_t>> item_counts();

  pg::Connection& connection() { return db_; }

 private:
  FleetStore(pg::Connection db, StoreOptions options)
      : db_(std::move(db)), options_(std::move(options)) {}
  Result<IngestReport> ingest_once(const IngestPlan& plan);

  pg::Connection db_;
  StoreOptions options_;
};

}  // namespace fleet
