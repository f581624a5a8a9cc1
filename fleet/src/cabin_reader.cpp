#include "fleet/cabin_reader.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>

#include "fleet/flight_contribution.hpp"
#include "fleet/unit_calibrations.hpp"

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

constexpr std::string_view kInstallationsSince = R"sql(
SELECT installation_id, unit_serial, seat_id, from_ms, to_ms
FROM seat_installations WHERE installation_id > ?1 ORDER BY installation_id LIMIT ?2)sql";

constexpr std::string_view kInstallationEnd =
    "SELECT unit_serial, seat_id, from_ms, to_ms FROM seat_installations WHERE installation_id = "
    "?1";

constexpr std::string_view kLatestManifest =
    "SELECT audit_id, detail FROM audit_log WHERE kind = 'manifest' ORDER BY audit_id DESC LIMIT 1";

// What the hub restores to a unit now: storage's latest_unit_calibration.
constexpr std::string_view kUnitRestored = R"sql(
SELECT created_ms FROM calibration_sets WHERE unit_serial = ?1
ORDER BY received_ms DESC, rowid DESC LIMIT 1)sql";

constexpr std::string_view kSetDocument =
    "SELECT calibration_json FROM calibration_sets WHERE set_id = ?1";

constexpr std::string_view kProfileHeld = "SELECT 1 FROM profiles WHERE passenger_id = ?1";

// The hub's own drift records are named "hub-drift-<seat>-<since>" (cabin-hub's hub_pressure).
constexpr std::string_view kDriftPrefix = "hub-drift-";

// The ground's key for an installation: what it is, not the hub's row number, so a hub whose file
// was replaced (its numbers counting from 1 again) sends the same installation under the same id.
std::string installation_key(std::string_view aircraft_id, const std::string& seat_id,
                             const std::string& unit_serial, std::int64_t from_ms) {
  return std::string(aircraft_id) + "/" + seat_id + "/" + unit_serial + "/" +
         std::to_string(from_ms);
}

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
      // A set brought from another aircraft is on the ground already, under its own id.
      if (is_imported_set_id(s.column_text(1))) continue;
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
      if (auto flight = flight_contribution(aircraft_id, out.items.audit_rows.back())) {
        out.items.contributions.push_back(std::move(*flight));
      }
    }
  }
  if (auto s = read_installations(aircraft_id, n, out); !s.ok()) return s.error();
  return out;
}

// New installations past the mark (and the removal of any already ended), then the end of those
// sent while open.
Status CabinReader::read_installations(std::string_view aircraft_id, std::int64_t limit,
                                       CabinDelta& out) {
  std::vector<std::int64_t> still_open;
  for (std::int64_t id : out.marks.open_installations) {
    auto stmt = db_.cached(kInstallationEnd);
    if (!stmt.ok()) return from_storage(stmt.error(), "seat installations");
    (*stmt)->bind(1, id);
    auto row = (*stmt)->step();
    if (!row.ok()) return from_storage(row.error(), "seat installations");
    const auto& s = **stmt;
    if (*row && s.column_optional_int64(3)) {
      out.items.removals.push_back(
          {.installation_id =
               installation_key(aircraft_id, s.column_text(1), s.column_text(0), s.column_int64(2)),
           .to_ms = *s.column_optional_int64(3)});
    } else if (*row) {
      still_open.push_back(id);
    }
  }
  auto stmt = db_.cached(kInstallationsSince);
  if (!stmt.ok()) return from_storage(stmt.error(), "seat installations");
  (*stmt)->bind(1, out.marks.installation_id).bind(2, limit);
  while (true) {
    auto row = (*stmt)->step();
    if (!row.ok()) return from_storage(row.error(), "seat installations");
    if (!*row) break;
    const auto& s = **stmt;
    out.marks.installation_id = s.column_int64(0);
    Installation i{.installation_id = installation_key(aircraft_id, s.column_text(2),
                                                       s.column_text(1), s.column_int64(3)),
                   .unit_serial = s.column_text(1),
                   .seat_id = s.column_text(2),
                   .from_ms = s.column_int64(3)};
    if (const auto to_ms = s.column_optional_int64(4)) {
      out.items.removals.push_back({.installation_id = i.installation_id, .to_ms = *to_ms});
    } else {
      still_open.push_back(s.column_int64(0));
    }
    out.items.installations.push_back(std::move(i));
  }
  std::sort(still_open.begin(), still_open.end());
  out.marks.open_installations = std::move(still_open);
  return {};
}

Result<std::optional<HubManifest>> CabinReader::latest_manifest() {
  auto stmt = db_.cached(kLatestManifest);
  if (!stmt.ok()) return from_storage(stmt.error(), "manifest");
  auto row = (*stmt)->step();
  if (!row.ok()) return from_storage(row.error(), "manifest");
  if (!*row) return std::optional<HubManifest>();
  HubManifest m{.audit_id = (*stmt)->column_int64(0)};
  const auto detail = nlohmann::json::parse((*stmt)->column_text(1), nullptr, false);
  const auto ids = detail.is_object() ? detail.find("passengers") : detail.end();
  if (!detail.is_object() || ids == detail.end() || !ids->is_array()) {
    return Error{ErrorCode::kInvalidArgument,
                 "manifest: audit row " + std::to_string(m.audit_id) + " lists no passengers"};
  }
  for (const auto& id : *ids) {
    if (id.is_string()) m.passengers.push_back(id.get<std::string>());
  }
  return std::optional<HubManifest>(std::move(m));
}

Result<std::set<std::string>> CabinReader::profiles_held(
    const std::vector<std::string>& passenger_ids) {
  std::set<std::string> held;
  for (const std::string& id : passenger_ids) {
    auto stmt = db_.cached(kProfileHeld);
    if (!stmt.ok()) return from_storage(stmt.error(), "profiles");
    (*stmt)->bind(1, id);
    auto row = (*stmt)->step();
    if (!row.ok()) return from_storage(row.error(), "profiles");
    if (*row) held.insert(id);
  }
  return held;
}

Result<HubUnitSets> CabinReader::unit_sets(const std::vector<std::string>& units,
                                           const std::vector<std::string>& set_ids) {
  HubUnitSets out;
  for (const std::string& unit : units) {
    auto stmt = db_.cached(kUnitRestored);
    if (!stmt.ok()) return from_storage(stmt.error(), "calibration sets of unit " + unit);
    (*stmt)->bind(1, unit);
    auto row = (*stmt)->step();
    if (!row.ok()) return from_storage(row.error(), "calibration sets of unit " + unit);
    if (*row) out.restored_created_ms[unit] = (*stmt)->column_int64(0);
  }
  for (const std::string& id : set_ids) {
    auto stmt = db_.cached(kSetDocument);
    if (!stmt.ok()) return from_storage(stmt.error(), "calibration set " + id);
    (*stmt)->bind(1, id);
    auto row = (*stmt)->step();
    if (!row.ok()) return from_storage(row.error(), "calibration set " + id);
    if (*row) out.documents[id] = (*stmt)->column_text(0);
  }
  return out;
}

}  // namespace fleet
