// FleetStore: opening, and what the fleet reads back (sync state, conflicts, merged profiles).
// The ingest itself is in ingest.cpp.
#include "fleet/fleet_store.hpp"

#include <chrono>

#include "fleet/schema.hpp"

namespace fleet {

namespace {

constexpr std::string_view kSelectSync = R"sql(
SELECT aircraft_id, confirmed_seq, highest_seq, updated_ms FROM sync_state
WHERE aircraft_id = $1)sql";

constexpr std::string_view kSelectConflicts = R"sql(
SELECT conflict_id, item_kind, item_key, encode(stored_sha256, 'hex'),
       encode(received_sha256, 'hex'), received_content::text, aircraft_id, batch_seq,
       received_ms
FROM ingest_conflicts ORDER BY conflict_id LIMIT $1)sql";

constexpr std::string_view kSelectContributions = R"sql(
SELECT passenger_id, flight_id, seat_id, lower_kpa, upper_kpa, time_in_auto_ms, recorded_ms
FROM profile_contributions WHERE passenger_id = $1)sql";

constexpr std::string_view kSelectRecord = R"sql(
SELECT record_id, seat_id, kind, started_ms, finished_ms, passed, summary, details::text,
       duration_ms
FROM maintenance_records WHERE record_id = $1)sql";

constexpr std::string_view kSelectLedger = R"sql(
SELECT encode(content_sha256, 'hex') FROM ingest_ledger WHERE item_kind = $1 AND item_key = $2)sql";

constexpr std::string_view kCountItems = R"sql(
SELECT (SELECT count(*) FROM maintenance_records), (SELECT count(*) FROM calibration_sets),
       (SELECT count(*) FROM findings), (SELECT count(*) FROM cabin_audit),
       (SELECT count(*) FROM profile_contributions), (SELECT count(*) FROM installations),
       (SELECT count(*) FROM removals))sql";

TimeMs system_now_ms() {
  return std::chrono::duration_cast<std::chrono::milliseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

Error with_context(const Error& error, const std::string& what) {
  return Error{error.code, what + ": " + error.message};
}

// Built by appending: GCC 12 at -O3 warns falsely (-Wrestrict) on "\"" + text + "\"".
std::string in_quotes(std::string_view text) {
  std::string out;
  out.reserve(text.size() + 2);
  out += '"';
  out += text;
  out += '"';
  return out;
}

}  // namespace

Result<FleetStore> FleetStore::open(const std::string& conninfo, const StoreOptions& options) {
  Result<pg::Connection> db = pg::Connection::connect(conninfo, options.connect_timeout_s);
  if (!db.ok()) return db.error();
  if (Status s = migrate(*db); !s.ok()) return s.error();
  StoreOptions kept = options;
  if (!kept.now_ms) kept.now_ms = system_now_ms;
  return FleetStore(std::move(*db), std::move(kept));
}

Result<SyncState> FleetStore::sync_state(std::string_view aircraft_id) {
  const std::string what = "sync state of " + std::string(aircraft_id);
  auto rows = db_.run(kSelectSync, {std::string(aircraft_id)});
  if (!rows.ok()) return with_context(rows.error(), what);
  if (rows->rows() == 0) return Error{ErrorCode::kNotFound, what + ": no batch stored yet"};
  return SyncState{rows->text(0, 0), rows->int64(0, 1), rows->int64(0, 2), rows->int64(0, 3)};
}

Result<std::vector<Conflict>> FleetStore::conflicts(int limit) {
  auto rows = db_.run(kSelectConflicts, {pg::param(limit)});
  if (!rows.ok()) return with_context(rows.error(), "conflicts");
  std::vector<Conflict> out;
  for (int r = 0; r < rows->rows(); ++r) {
    Result<ItemKind> kind = parse_item_kind(rows->text(r, 1));
    if (!kind.ok()) return with_context(kind.error(), "conflicts");
    out.push_back(Conflict{rows->int64(r, 0), *kind, rows->text(r, 2), rows->text(r, 3),
                           rows->text(r, 4), rows->text(r, 5), rows->text(r, 6), rows->int64(r, 7),
                           rows->int64(r, 8)});
  }
  return out;
}

Result<MergedProfile> FleetStore::profile(std::string_view passenger_id) {
  const std::string what = "profile " + in_quotes(passenger_id);
  auto rows = db_.run(kSelectContributions, {std::string(passenger_id)});
  if (!rows.ok()) return with_context(rows.error(), what);
  if (rows->rows() == 0) return Error{ErrorCode::kNotFound, what + ": no contribution stored"};
  ProfileMerge merge{std::string(passenger_id)};
  for (int r = 0; r < rows->rows(); ++r) {
    ProfileContribution c;
    c.passenger_id = rows->text(r, 0);
    c.flight_id = rows->text(r, 1);
    c.seat_id = rows->text(r, 2);
    c.air_spring_kpa = {rows->float64(r, 3), rows->float64(r, 4)};
    c.time_in_auto_ms = rows->int64(r, 5);
    c.recorded_ms = rows->int64(r, 6);
    merge.add(c);
  }
  return merge.result();
}

Result<MaintenanceRecord> FleetStore::maintenance_record(std::string_view record_id) {
  const std::string what = "maintenance record " + in_quotes(record_id);
  auto rows = db_.run(kSelectRecord, {std::string(record_id)});
  if (!rows.ok()) return with_context(rows.error(), what);
  if (rows->rows() == 0) return Error{ErrorCode::kNotFound, what + ": not stored"};
  return MaintenanceRecord{rows->text(0, 0),  rows->text(0, 1),  rows->text(0, 2),
                           rows->int64(0, 3), rows->int64(0, 4), rows->boolean(0, 5),
                           rows->text(0, 6),  rows->text(0, 7),  rows->int64(0, 8)};
}

Result<std::string> FleetStore::ledger_sha256(ItemKind kind, std::string_view key) {
  const std::string what = std::string(to_string(kind)) + " " + in_quotes(key) + " in the ledger";
  auto rows = db_.run(kSelectLedger, {std::string(to_string(kind)), std::string(key)});
  if (!rows.ok()) return with_context(rows.error(), what);
  if (rows->rows() == 0) return Error{ErrorCode::kNotFound, what + ": not stored"};
  return rows->text(0, 0);
}

Result<std::map<ItemKind, std::int64_t>> FleetStore::item_counts() {
  auto rows = db_.run(kCountItems);
  if (!rows.ok()) return with_context(rows.error(), "item counts");
  std::map<ItemKind, std::int64_t> out;
  for (int k = 0; k < kItemKindCount; ++k) out[static_cast<ItemKind>(k)] = rows->int64(0, k);
  return out;
}

}  // namespace fleet
