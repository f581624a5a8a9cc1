#include "fleet/cabin_reader.hpp"

namespace fleet {

namespace {

constexpr std::string_view kRecordsSince = R"sql(
SELECT rowid, record_id, seat_id, kind, started_ms, finished_ms, passed, summary, details_json,
       duration_ms
FROM maintenance_records WHERE rowid > ?1 ORDER BY rowid LIMIT ?2)sql";

constexpr std::string_view kCalibrationsSince = R"sql(
SELECT rowid, set_id, seat_id, version, format_version, mat_name, created_ms, calibration_json
FROM calibration_sets WHERE rowid > ?1 ORDER BY rowid LIMIT ?2)sql";

constexpr std::string_view kAuditSince = R"sql(
SELECT audit_id, time_ms, actor, kind, seat_id, detail
FROM audit_log WHERE audit_id > ?1 ORDER BY audit_id LIMIT ?2)sql";

// The hub's own drift records are named "hub-drift-<seat>-<since>" (cabin-hub's hub_pressure).
constexpr std::string_view kDriftPrefix = "hub-drift-";

Error from_storage(const storage::Error& e, std::string_view what) {
  const bool later = e.code == storage::ErrorCode::kBusy || e.code == storage::ErrorCode::kIo;
  return Error{later ? ErrorCode::kUnreachable : ErrorCode::kInvalidArgument,
               std::string(what) + ": " + e.message};
}

}  // namespace

Result<CabinReader> CabinReader::open(const std::string& hub_db_path) {
  auto db = storage::Database::open(hub_db_path, {.read_only = true});
  if (!db.ok()) return from_storage(db.error(), "hub database");
  return CabinReader(std::move(*db));
}

Result<CabinDelta> CabinReader::read_since(std::string_view aircraft_id, const CabinMarks& marks,
                                           std::size_t limit) {
  CabinDelta out{.items = {.aircraft_id = std::string(aircraft_id)}, .marks = marks};
  const auto n = static_cast<std::int64_t>(limit);
  // One read transaction: the three tables from one snapshot.
  if (auto s = db_.exec_script("BEGIN", "read the hub's tables"); !s.ok()) {
    return from_storage(s.error(), "hub database");
  }
  struct EndRead {
    storage::Database& db;
    ~EndRead() { (void)db.exec_script("COMMIT", "end the read"); }
  } end_read{db_};

  {
    auto stmt = db_.cached(kRecordsSince);
    if (!stmt.ok()) return from_storage(stmt.error(), "maintenance records");
    (*stmt)->bind(1, marks.record_rowid).bind(2, n);
    while (true) {
      auto row = (*stmt)->step();
      if (!row.ok()) return from_storage(row.error(), "maintenance records");
      if (!*row) break;
      const auto& s = **stmt;
      MaintenanceRecord r{.record_id = s.column_text(1),
                          .seat_id = s.column_text(2),
                          .kind = s.column_text(3),
                          .started_ms = s.column_int64(4),
                          .finished_ms = s.column_int64(5),
                          .passed = s.column_bool(6),
                          .summary = s.column_text(7),
                          .details_json = s.column_text(8),
                          .duration_ms = s.column_int64(9)};
      out.marks.record_rowid = s.column_int64(0);
      if (r.kind == "finding") {
        out.items.findings.push_back(
            {.finding_id = r.record_id,
             .seat_id = r.seat_id,
             .time_ms = r.started_ms,
             .code = r.record_id.rfind(kDriftPrefix, 0) == 0 ? "pressure_drift" : "finding",
             .detail = r.summary});
      }
      out.items.records.push_back(std::move(r));
    }
  }
  {
    auto stmt = db_.cached(kCalibrationsSince);
    if (!stmt.ok()) return from_storage(stmt.error(), "calibration sets");
    (*stmt)->bind(1, marks.calibration_rowid).bind(2, n);
    while (true) {
      auto row = (*stmt)->step();
      if (!row.ok()) return from_storage(row.error(), "calibration sets");
      if (!*row) break;
      const auto& s = **stmt;
      out.marks.calibration_rowid = s.column_int64(0);
      out.items.calibration_sets.push_back({.set_id = s.column_text(1),
                                            .seat_id = s.column_text(2),
                                            .cabin_version = static_cast<int>(s.column_int64(3)),
                                            .format_version = static_cast<int>(s.column_int64(4)),
                                            .mat_name = s.column_text(5),
                                            .created_ms = s.column_int64(6),
                                            .calibration_json = s.column_text(7)});
    }
  }
  {
    auto stmt = db_.cached(kAuditSince);
    if (!stmt.ok()) return from_storage(stmt.error(), "audit log");
    (*stmt)->bind(1, marks.audit_id).bind(2, n);
    while (true) {
      auto row = (*stmt)->step();
      if (!row.ok()) return from_storage(row.error(), "audit log");
      if (!*row) break;
      const auto& s = **stmt;
      out.marks.audit_id = s.column_int64(0);
      out.items.audit_rows.push_back({.cabin_audit_id = s.column_int64(0),
                                      .time_ms = s.column_int64(1),
                                      .actor = s.column_text(2),
                                      .kind = s.column_text(3),
                                      .seat_id = s.column_optional_text(4),
                                      .detail = s.column_text(5)});
    }
  }
  return out;
}

}  // namespace fleet
