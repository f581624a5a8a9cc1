#include "fleet/fleet_queries.hpp"

namespace fleet {

namespace {

constexpr std::string_view kAircraftExists = "SELECT 1 FROM aircraft WHERE aircraft_id = $1";
constexpr std::string_view kUnitExists = "SELECT 1 FROM seat_units WHERE unit_serial = $1";

constexpr std::string_view kDue = R"sql(
SELECT p.aircraft_id, p.seat_id,
       (SELECT i.unit_serial FROM installation_periods i
        WHERE i.aircraft_id = p.aircraft_id AND i.seat_id = p.seat_id AND i.to_ms IS NULL
        ORDER BY i.from_ms DESC LIMIT 1) AS unit_serial,
       last.finished_ms AS last_recalibrated_ms,
       CASE WHEN last.finished_ms IS NULL THEN NULL
            ELSE ($1::bigint - last.finished_ms) / 86400000 END AS age_days
FROM seat_positions p
LEFT JOIN LATERAL (
  SELECT max(r.finished_ms) AS finished_ms FROM maintenance_records r
  WHERE r.aircraft_id = p.aircraft_id AND r.seat_id = p.seat_id AND r.kind = 'recalibrate'
    AND r.passed) last ON true
WHERE ($3::text IS NULL OR p.aircraft_id = $3)
  AND (last.finished_ms IS NULL OR last.finished_ms < $1::bigint - $2::bigint)
ORDER BY last.finished_ms NULLS FIRST, p.aircraft_id, p.seat_id)sql";

// A unit's positions while it sat there, for the filter on events.
constexpr std::string_view kEvents = R"sql(
WITH e AS (
  SELECT 'finding' AS source, f.finding_id AS id, f.aircraft_id, f.seat_id, f.time_ms,
         f.code AS what, f.detail
  FROM findings f
  UNION ALL
  SELECT 'fault', r.record_id, r.aircraft_id, r.seat_id, r.started_ms, r.kind, r.summary
  FROM maintenance_records r WHERE r.kind = 'fault')
SELECT e.source, e.id, e.aircraft_id, e.seat_id, e.time_ms, e.what, e.detail FROM e
WHERE ($1::text IS NULL OR e.aircraft_id = $1)
  AND ($2::text IS NULL OR e.seat_id = $2)
  AND ($3::bigint IS NULL OR e.time_ms >= $3)
  AND ($4::bigint IS NULL OR e.time_ms < $4)
  AND ($5::text IS NULL OR EXISTS (
        SELECT 1 FROM installation_periods i
        WHERE i.unit_serial = $5 AND i.aircraft_id = e.aircraft_id AND i.seat_id = e.seat_id
          AND e.time_ms >= i.from_ms AND (i.to_ms IS NULL OR e.time_ms < i.to_ms)))
ORDER BY e.time_ms, e.id)sql";

constexpr std::string_view kUnitHistory = R"sql(
SELECT 'installed' AS event, i.aircraft_id, i.seat_id, i.from_ms AS time_ms,
       i.installation_id AS id, '' AS kind, NULL::boolean AS passed, '' AS summary
FROM installation_periods i WHERE i.unit_serial = $1
UNION ALL
SELECT 'removed', i.aircraft_id, i.seat_id, i.to_ms, i.installation_id, '', NULL, ''
FROM installation_periods i WHERE i.unit_serial = $1 AND i.to_ms IS NOT NULL
UNION ALL
SELECT 'record', r.aircraft_id, r.seat_id, r.started_ms, r.record_id, r.kind, r.passed, r.summary
FROM maintenance_records r JOIN installation_periods i
  ON i.unit_serial = $1 AND i.aircraft_id = r.aircraft_id AND i.seat_id = r.seat_id
 AND r.started_ms >= i.from_ms AND (i.to_ms IS NULL OR r.started_ms < i.to_ms)
ORDER BY time_ms, event, id)sql";

constexpr std::string_view kSyncStatus = R"sql(
SELECT s.aircraft_id, s.confirmed_seq, s.highest_seq, s.highest_seq - s.confirmed_seq AS gap,
       s.updated_ms AS last_sync_ms, b.items AS last_batch_items,
       (SELECT count(*) FROM erasure_pending e WHERE e.aircraft_id = s.aircraft_id)
         AS erasures_pending
FROM sync_state s
LEFT JOIN ingest_batches b ON b.aircraft_id = s.aircraft_id AND b.batch_seq = s.highest_seq
WHERE ($1::text IS NULL OR s.aircraft_id = $1)
ORDER BY s.aircraft_id)sql";

constexpr std::string_view kDrift = R"sql(
SELECT f.aircraft_id, f.seat_id, count(*) AS findings, min(f.time_ms) AS first_ms,
       max(f.time_ms) AS last_ms
FROM findings f WHERE f.code = 'pressure_drift'
GROUP BY f.aircraft_id, f.seat_id
ORDER BY count(*) DESC, max(f.time_ms) DESC, f.aircraft_id, f.seat_id
LIMIT $1)sql";

pg::Param optional_param(const std::optional<std::string>& v) {
  return v ? pg::Param(*v) : pg::Param(std::nullopt);
}
pg::Param optional_param(const std::optional<TimeMs>& v) {
  return v ? pg::Param(pg::param(*v)) : pg::Param(std::nullopt);
}

ReportTable table_of(const pg::QueryResult& rows, std::vector<ReportColumn> columns) {
  ReportTable t{.columns = std::move(columns)};
  for (int r = 0; r < rows.rows(); ++r) {
    std::vector<std::optional<std::string>> row;
    for (int c = 0; c < rows.columns(); ++c) row.push_back(rows.optional_text(r, c));
    t.rows.push_back(std::move(row));
  }
  return t;
}

Error with_context(const Error& e, std::string_view what) {
  return Error{e.code, std::string(what) + ": " + e.message};
}

}  // namespace

Status FleetQueries::require_aircraft(const std::optional<std::string>& aircraft_id) {
  if (!aircraft_id) return {};
  auto rows = db_.run(kAircraftExists, {*aircraft_id});
  if (!rows.ok()) return with_context(rows.error(), "aircraft " + *aircraft_id);
  if (rows->rows() == 0) {
    return Error{ErrorCode::kNotFound, "no aircraft " + *aircraft_id + " in the fleet database"};
  }
  return {};
}

Status FleetQueries::require_unit(const std::string& unit_serial) {
  auto rows = db_.run(kUnitExists, {unit_serial});
  if (!rows.ok()) return with_context(rows.error(), "unit " + unit_serial);
  if (rows->rows() == 0) {
    return Error{ErrorCode::kNotFound, "no seat unit " + unit_serial + " in the fleet database"};
  }
  return {};
}

Result<ReportTable> FleetQueries::due(TimeMs now_ms, std::int64_t older_than_ms,
                                      const std::optional<std::string>& aircraft_id) {
  if (auto s = require_aircraft(aircraft_id); !s.ok()) return s.error();
  auto rows =
      db_.run(kDue, {pg::param(now_ms), pg::param(older_than_ms), optional_param(aircraft_id)});
  if (!rows.ok()) return with_context(rows.error(), "due");
  return table_of(*rows, {{"aircraft_id"},
                          {"seat_id"},
                          {"unit_serial"},
                          {"last_recalibrated_ms", true},
                          {"age_days", true}});
}

Result<ReportTable> FleetQueries::events(const EventFilter& f) {
  if (auto s = require_aircraft(f.aircraft_id); !s.ok()) return s.error();
  if (f.unit_serial) {
    if (auto s = require_unit(*f.unit_serial); !s.ok()) return s.error();
  }
  auto rows = db_.run(kEvents, {optional_param(f.aircraft_id), optional_param(f.seat_id),
                                optional_param(f.since_ms), optional_param(f.until_ms),
                                optional_param(f.unit_serial)});
  if (!rows.ok()) return with_context(rows.error(), "findings");
  return table_of(
      *rows,
      {{"source"}, {"id"}, {"aircraft_id"}, {"seat_id"}, {"time_ms", true}, {"what"}, {"detail"}});
}

Result<ReportTable> FleetQueries::unit_history(const std::string& unit_serial) {
  if (auto s = require_unit(unit_serial); !s.ok()) return s.error();
  auto rows = db_.run(kUnitHistory, {unit_serial});
  if (!rows.ok()) return with_context(rows.error(), "history of " + unit_serial);
  ReportTable t = table_of(*rows, {{"event"},
                                   {"aircraft_id"},
                                   {"seat_id"},
                                   {"time_ms", true},
                                   {"id"},
                                   {"kind"},
                                   {"passed", true},
                                   {"summary"}});
  for (auto& row : t.rows) {  // PostgreSQL's text form of a boolean is t / f
    if (row[6]) row[6] = *row[6] == "t" ? "true" : "false";
  }
  return t;
}

Result<ReportTable> FleetQueries::sync_status(const std::optional<std::string>& aircraft_id) {
  if (auto s = require_aircraft(aircraft_id); !s.ok()) return s.error();
  auto rows = db_.run(kSyncStatus, {optional_param(aircraft_id)});
  if (!rows.ok()) return with_context(rows.error(), "sync status");
  return table_of(*rows, {{"aircraft_id"},
                          {"confirmed_seq", true},
                          {"highest_seq", true},
                          {"gap", true},
                          {"last_sync_ms", true},
                          {"last_batch_items", true},
                          {"erasures_pending", true}});
}

Result<ReportTable> FleetQueries::drift_ranking(int limit) {
  auto rows = db_.run(kDrift, {pg::param(static_cast<std::int64_t>(limit))});
  if (!rows.ok()) return with_context(rows.error(), "drift ranking");
  return table_of(
      *rows,
      {{"aircraft_id"}, {"seat_id"}, {"findings", true}, {"first_ms", true}, {"last_ms", true}});
}

}  // namespace fleet
