// The SQL of one ingest, in the order a transaction runs it (docs/fleet.md "Concurrency": the
// same order in every server, keys sorted, so overlapping batches wait for each other instead
// of deadlocking). Batches travel as one jsonb parameter per statement: a whole kind's rows in
// one round trip, with no SQL text built from values.
#pragma once

#include <array>
#include <string_view>

#include "fleet/content.hpp"

namespace fleet::sql {

inline constexpr std::string_view kUpsertAircraft =
    "INSERT INTO aircraft (aircraft_id, first_seen_ms) VALUES ($1, $2) ON CONFLICT DO NOTHING";

inline constexpr std::string_view kUpsertPositions = R"sql(
INSERT INTO seat_positions (aircraft_id, seat_id)
SELECT $1, s FROM jsonb_array_elements_text($2::jsonb) AS s
ON CONFLICT DO NOTHING)sql";

inline constexpr std::string_view kUpsertUnits = R"sql(
INSERT INTO seat_units (unit_serial, first_seen_ms)
SELECT s, $2 FROM jsonb_array_elements_text($1::jsonb) AS s
ON CONFLICT DO NOTHING)sql";

inline constexpr std::string_view kUpsertPassengers = R"sql(
INSERT INTO passengers (passenger_id, first_seen_ms)
SELECT s, $2 FROM jsonb_array_elements_text($1::jsonb) AS s
ON CONFLICT DO NOTHING)sql";

// The claim: a row for each key not yet in the ledger. A key another transaction holds
// uncommitted makes this wait for it; then it is this one's only if that one rolled back.
inline constexpr std::string_view kClaim = R"sql(
INSERT INTO ingest_ledger (item_kind, item_key, content_sha256, aircraft_id, batch_seq,
                           received_ms)
SELECT x.k, x.key, decode(x.h, 'hex'), $2, $3, $4
FROM jsonb_to_recordset($1::jsonb) AS x(k text, key text, h text)
ON CONFLICT DO NOTHING
RETURNING item_kind, item_key)sql";

// Read committed: this statement's snapshot includes whatever the claim above waited for.
inline constexpr std::string_view kStoredHashes = R"sql(
SELECT l.item_kind, l.item_key, encode(l.content_sha256, 'hex')
FROM ingest_ledger AS l
JOIN jsonb_to_recordset($1::jsonb) AS x(k text, key text)
  ON l.item_kind = x.k AND l.item_key = x.key)sql";

// One INSERT per kind, from the items' canonical content; $2 batch_seq, $3 received_ms.
inline constexpr std::array<std::string_view, kItemKindCount> kInsertItems = {
    R"sql(
INSERT INTO maintenance_records (record_id, aircraft_id, seat_id, kind, started_ms, finished_ms,
                                 passed, summary, details, duration_ms, batch_seq, received_ms)
SELECT record_id, aircraft_id, seat_id, kind, started_ms, finished_ms, passed, summary, details,
       duration_ms, $2, $3
FROM jsonb_to_recordset($1::jsonb) AS x(record_id text, aircraft_id text, seat_id text, kind text,
  started_ms bigint, finished_ms bigint, passed boolean, summary text, details jsonb,
  duration_ms bigint))sql",
    R"sql(
INSERT INTO calibration_sets (set_id, aircraft_id, seat_id, cabin_version, format_version,
                              mat_name, created_ms, calibration, batch_seq, received_ms)
SELECT set_id, aircraft_id, seat_id, cabin_version, format_version, mat_name, created_ms,
       calibration, $2, $3
FROM jsonb_to_recordset($1::jsonb) AS x(set_id text, aircraft_id text, seat_id text,
  cabin_version integer, format_version integer, mat_name text, created_ms bigint,
  calibration jsonb))sql",
    R"sql(
INSERT INTO findings (finding_id, aircraft_id, seat_id, time_ms, code, detail, batch_seq,
                      received_ms)
SELECT finding_id, aircraft_id, seat_id, time_ms, code, detail, $2, $3
FROM jsonb_to_recordset($1::jsonb) AS x(finding_id text, aircraft_id text, seat_id text,
  time_ms bigint, code text, detail text))sql",
    R"sql(
INSERT INTO cabin_audit (aircraft_id, cabin_audit_id, time_ms, actor, kind, seat_id, detail,
                         batch_seq, received_ms)
SELECT aircraft_id, cabin_audit_id, time_ms, actor, kind, seat_id, detail, $2, $3
FROM jsonb_to_recordset($1::jsonb) AS x(aircraft_id text, cabin_audit_id bigint, time_ms bigint,
  actor text, kind text, seat_id text, detail text))sql",
    R"sql(
INSERT INTO profile_contributions (passenger_id, flight_id, aircraft_id, seat_id, lower_kpa,
                                   upper_kpa, time_in_auto_ms, recorded_ms, batch_seq,
                                   received_ms)
SELECT passenger_id, flight_id, aircraft_id, seat_id, lower_kpa, upper_kpa, time_in_auto_ms,
       recorded_ms, $2, $3
FROM jsonb_to_recordset($1::jsonb) AS x(passenger_id text, flight_id text, aircraft_id text,
  seat_id text, lower_kpa double precision, upper_kpa double precision, time_in_auto_ms bigint,
  recorded_ms bigint))sql",
    R"sql(
INSERT INTO installations (installation_id, unit_serial, aircraft_id, seat_id, from_ms,
                           batch_seq, received_ms)
SELECT installation_id, unit_serial, aircraft_id, seat_id, from_ms, $2, $3
FROM jsonb_to_recordset($1::jsonb) AS x(installation_id text, unit_serial text,
  aircraft_id text, seat_id text, from_ms bigint))sql",
    R"sql(
INSERT INTO removals (installation_id, aircraft_id, to_ms, batch_seq, received_ms)
SELECT installation_id, aircraft_id, to_ms, $2, $3
FROM jsonb_to_recordset($1::jsonb) AS x(installation_id text, aircraft_id text, to_ms bigint))sql",
};

inline constexpr std::string_view kInsertConflicts = R"sql(
INSERT INTO ingest_conflicts (item_kind, item_key, stored_sha256, received_sha256,
                              received_content, aircraft_id, batch_seq, received_ms)
SELECT x.k, x.key, decode(x.stored, 'hex'), decode(x.h, 'hex'), x.content, $2, $3, $4
FROM jsonb_to_recordset($1::jsonb) AS x(k text, key text, stored text, h text, content jsonb)
ON CONFLICT (item_kind, item_key, received_sha256) DO NOTHING)sql";

inline constexpr std::string_view kInsertBatch = R"sql(
INSERT INTO ingest_batches (aircraft_id, batch_seq, items, inserted, duplicates, conflicts,
                            received_ms)
VALUES ($1, $2, $3, $4, $5, $6, $7)
ON CONFLICT DO NOTHING
RETURNING batch_seq)sql";

// Last, so a batch holds its aircraft's sync row only for the end of its transaction.
inline constexpr std::string_view kLockSync = R"sql(
INSERT INTO sync_state (aircraft_id, confirmed_seq, highest_seq, updated_ms)
VALUES ($1, 0, $2, $3)
ON CONFLICT (aircraft_id) DO UPDATE
  SET highest_seq = greatest(sync_state.highest_seq, excluded.highest_seq),
      updated_ms = excluded.updated_ms
RETURNING confirmed_seq)sql";

inline constexpr std::string_view kBatchesAfter = R"sql(
SELECT batch_seq FROM ingest_batches WHERE aircraft_id = $1 AND batch_seq > $2
ORDER BY batch_seq LIMIT 100000)sql";

inline constexpr std::string_view kSetConfirmed =
    "UPDATE sync_state SET confirmed_seq = $2 WHERE aircraft_id = $1";

}  // namespace fleet::sql
